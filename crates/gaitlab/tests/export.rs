//! `gaitlab export` of poses as NAOqi keyframes, and of a continuous walker as
//! ONNX with its spec (the ONNX exports are checked against onnxruntime in
//! python/tests/test_export.py and test_onnx_box.py).

use crate::common;

use std::path::{Path, PathBuf};

use common::{absent_dir, assert_ran, empty_dir, gaitlab, nao};
use gait_runs::cycle::Cycle;
use gait_runs::prelude::PoseLibrary;

fn library() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../python/tests/data/poses.toml")
}

fn read(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn a_library_becomes_keyframes_in_radians_at_its_pace() {
    let dir = empty_dir("keyframes");
    let out = dir.join("poses.json");
    let spec = format!("poses:{}", library().display());
    let run = gaitlab()
        .args(["export", &spec, "--seconds-per-pose", "0.5", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_ran(&run);
    let k = read(&out);
    let names: Vec<&str> = k["names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert_eq!(names.len(), 26);
    assert_eq!(k["pose_ids"], serde_json::json!([1, 2, 3, 4]));
    assert_eq!(k["isAbsolute"], true);
    let ankle = names.iter().position(|n| *n == "LAnklePitch").unwrap();
    let hand = names.iter().position(|n| *n == "LHand").unwrap();
    // Pose 2 has LAnklePitch -34 degrees; a hand stays an opening.
    let a = k["angleLists"][ankle][1].as_f64().unwrap();
    assert!((a - (-34f64).to_radians()).abs() < 1e-12, "{a}");
    assert_eq!(k["angleLists"][hand][1], 0.0);
    for times in k["timeLists"].as_array().unwrap() {
        assert_eq!(times, &serde_json::json!([0.5, 1.0, 1.5, 2.0]));
    }
}

#[test]
fn a_cycle_becomes_keyframes_repeated_at_its_action_time() {
    let dir = empty_dir("keyframes-cycle");
    let lib = PoseLibrary::load(&library(), &nao()).unwrap();
    let cycle = Cycle {
        walker: "test".into(),
        action_time_s: 0.25,
        poses: vec![lib.pose[1].clone(), lib.pose[2].clone()],
        period_s: 0.5,
        stride_m: 0.0,
        duty_factor: [0.5, 0.5],
        speed_cm_s: 0.0,
        run_s: 1.0,
        repeat_share: 1.0,
        method: Default::default(),
    };
    let file = dir.join("cycle.json");
    std::fs::write(&file, serde_json::to_string(&cycle).unwrap()).unwrap();
    let out = dir.join("cycle-keys.json");
    let run = gaitlab()
        .args([
            "export",
            &format!("cycle:{}", file.display()),
            "--repeat",
            "3",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_ran(&run);
    let k = read(&out);
    assert_eq!(k["pose_ids"], serde_json::json!([2, 3, 2, 3, 2, 3]));
    assert_eq!(
        k["timeLists"][0],
        serde_json::json!([0.25, 0.5, 0.75, 1.0, 1.25, 1.5])
    );
}

#[test]
fn a_cycle_with_a_knee_at_1e6_degrees_is_refused_by_eval_and_export() {
    let dir = empty_dir("cycle-knee");
    let lib = PoseLibrary::load(&library(), &nao()).unwrap();
    let mut pose = lib.pose[1].clone();
    pose.joint_deg.insert("LKneePitch".into(), 1e6);
    let cycle = Cycle {
        walker: "test".into(),
        action_time_s: 0.25,
        poses: vec![lib.pose[2].clone(), pose],
        period_s: 0.5,
        stride_m: 0.0,
        duty_factor: [0.5, 0.5],
        speed_cm_s: 0.0,
        run_s: 1.0,
        repeat_share: 1.0,
        method: Default::default(),
    };
    let file = dir.join("cycle.json");
    std::fs::write(&file, serde_json::to_string(&cycle).unwrap()).unwrap();
    let spec = format!("cycle:{}", file.display());
    let out = dir.join("keys.json");
    let eval = ["eval", &spec, "--trials", "1", "--seconds", "1"];
    let export = ["export", &spec, "--out", &out.display().to_string()];
    for args in [&eval[..], &export[..]] {
        let run = gaitlab().args(args).output().unwrap();
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(
            run.status.code() == Some(1)
                && err.contains(&format!("invalid cycle file {}", file.display()))
                && err.contains("poses[1]: pose 2: joint_deg.LKneePitch = 1000000.000 is outside"),
            "{args:?}: {err}"
        );
    }
    assert!(!out.exists());
}

#[test]
fn export_refuses_bad_requests_and_writes_nothing() {
    let dir = empty_dir("keyframes-bad");
    let spec = format!("poses:{}", library().display());
    for (args, says) in [
        (
            vec!["export", &spec, "--out", "k.txt"],
            "keyframes are a .json file",
        ),
        (
            vec![
                "export",
                &spec,
                "--seconds-per-pose",
                "0",
                "--out",
                "k.json",
            ],
            "--seconds-per-pose 0",
        ),
        (
            vec!["export", "poses:nowhere.toml", "--out", "k.json"],
            "nowhere.toml",
        ),
        (
            vec!["export", "nowhere.safetensors", "--out", "k.onnx"],
            "nowhere",
        ),
    ] {
        let run = gaitlab().current_dir(&dir).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(
            !run.status.success() && err.contains(says),
            "{args:?}: {err}"
        );
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

/// The protobuf fields of `b` numbered `field` that are length-delimited (the
/// ONNX writer's messages hold only those and varints).
fn submessages(b: &[u8], field: u64) -> Vec<&[u8]> {
    fn varint(b: &[u8], at: &mut usize) -> u64 {
        let mut v = 0;
        for shift in (0..64).step_by(7) {
            let byte = b[*at];
            *at += 1;
            v |= u64::from(byte & 0x7f) << shift;
            if byte < 0x80 {
                break;
            }
        }
        v
    }
    let (mut at, mut out) = (0, Vec::new());
    while at < b.len() {
        let key = varint(b, &mut at);
        if key & 7 == 0 {
            varint(b, &mut at);
        } else {
            let len = varint(b, &mut at) as usize;
            if key >> 3 == field {
                out.push(&b[at..at + len]);
            }
            at += len;
        }
    }
    out
}

/// The name and feature width of an ONNX model's graph input (`field` 11) or
/// output (12), a `[N, width]` float tensor.
fn onnx_port(model: &[u8], field: u64) -> (String, u64) {
    let graph = submessages(model, 7)[0];
    let info = submessages(graph, field)[0];
    let name = String::from_utf8(submessages(info, 1)[0].to_vec()).unwrap();
    let tensor = submessages(submessages(info, 2)[0], 1)[0];
    let dims = submessages(submessages(tensor, 2)[0], 1);
    assert_eq!(dims.len(), 2, "[N, width]");
    // Dimension.dim_value: key 0x08, then the varint (widths below 128 here).
    assert_eq!(dims[1][0], 0x08);
    (name, u64::from(dims[1][1]))
}

#[test]
fn a_continuous_walker_exports_as_onnx_with_a_spec_that_names_every_input_and_output() {
    let run = absent_dir("export-continuous");
    let preset = run.with_extension("toml");
    std::fs::copy(common::tiny_joint_walk_preset(), &preset).unwrap();
    let learn = gaitlab()
        .args(["walk", "continuous", "--preset"])
        .arg(&preset)
        .arg("--out")
        .arg(&*run)
        .output()
        .unwrap();
    assert_ran(&learn);

    let dir = empty_dir("export-continuous-out");
    let out = dir.join("walker.onnx");
    let export = gaitlab()
        .args(["export", &format!("walker:{}", run.display()), "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_ran(&export);
    let said = String::from_utf8_lossy(&export.stdout);
    assert!(
        said.contains("walker.onnx") && said.contains("walker.spec.json"),
        "{said}"
    );

    let model = std::fs::read(&out).unwrap();
    let spec = read(&dir.join("walker.spec.json"));
    let (input, inputs) = onnx_port(&model, 11);
    let (output, outputs) = onnx_port(&model, 12);
    assert_eq!((input.as_str(), output.as_str()), ("observation", "action"));
    assert_eq!(spec["input"]["shape"], serde_json::json!(["N", inputs]));
    assert_eq!(spec["output"]["shape"], serde_json::json!(["N", outputs]));
    let observation = spec["observation"].as_array().unwrap();
    let action = spec["action"].as_array().unwrap();
    assert_eq!(observation.len() as u64, inputs, "one entry per input");
    assert_eq!(action.len() as u64, outputs, "one entry per output");
    for (k, o) in observation.iter().enumerate() {
        assert_eq!(o["index"], k as u64);
    }
    // 3 gravity + 3 gyro + 12 encoders + 12 speeds + 8 FSRs + 11 last actions
    // + cos, sin + command on the NAO, whose RHipYawPitch follows LHipYawPitch.
    assert_eq!((inputs, outputs), (53, 11));
    assert_eq!(observation[6]["name"], "LHipYawPitch_angle_minus_default");
    assert_eq!(observation[49]["name"], "phase_cos");
    assert_eq!(spec["followers"][0]["joint"], "RHipYawPitch");
    let robot = nao();
    let knee = &action[3];
    assert_eq!(knee["joint"], "LKneePitch");
    let id = robot.joints.find("LKneePitch").unwrap();
    assert_eq!(knee["default_rad"].as_f64(), Some(robot.stand_init[id]));
    assert_eq!(knee["scale_rad_per_unit"].as_f64(), Some(0.25));
    assert_eq!(spec["rate"]["hz"].as_f64(), Some(50.0));
    assert_eq!(spec["phase"]["frequency_hz"].as_f64(), Some(1.5));
    for check in spec["checks"].as_array().unwrap() {
        assert_eq!(
            check["observation"].as_array().unwrap().len() as u64,
            inputs
        );
        assert_eq!(check["action"].as_array().unwrap().len() as u64, outputs);
    }

    // The run's `walker/` folder names the same walker.
    let again = dir.join("again.onnx");
    let export = gaitlab()
        .arg("export")
        .arg(run.join("walker"))
        .arg("--out")
        .arg(&again)
        .output()
        .unwrap();
    assert_ran(&export);
    assert!(
        std::fs::read(&again).unwrap() == model,
        "one walker, one file"
    );
    assert!(dir.join("again.spec.json").is_file());
}

#[test]
fn a_continuous_walker_for_another_robot_or_file_is_refused_and_nothing_written() {
    let run = absent_dir("export-continuous-bad");
    let preset = run.with_extension("toml");
    std::fs::copy(common::tiny_joint_walk_preset(), &preset).unwrap();
    let learn = gaitlab()
        .args(["walk", "continuous", "--preset"])
        .arg(&preset)
        .arg("--out")
        .arg(&*run)
        .output()
        .unwrap();
    assert_ran(&learn);
    let dir = empty_dir("export-continuous-bad-out");
    let biped = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/biped12/biped12.toml");
    let walker = format!("walker:{}", run.display());
    for (args, says) in [
        (
            vec!["export", &walker, "--out", "w.txt"],
            "the model is an .onnx file",
        ),
        (
            vec![
                "--robot",
                biped.to_str().unwrap(),
                "export",
                &walker,
                "--out",
                "w.onnx",
            ],
            "its policy takes 53 observations and gives 11 actions",
        ),
    ] {
        let out = gaitlab().current_dir(&dir).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains(says),
            "{args:?}: {err}"
        );
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}
