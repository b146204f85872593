//! `gaitlab export` of poses as NAOqi keyframes (the ONNX export is checked
//! against onnxruntime in python/tests/test_export.py).

mod common;

use std::path::{Path, PathBuf};

use common::{assert_ran, empty_dir, gaitlab, nao};
use gait_runs::cycle::Cycle;
use gait_tasks::PoseLibrary;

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
