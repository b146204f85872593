//! `gaitlab poses` and `gaitlab fall` end to end on a tiny budget.

use std::path::Path;

use gait_runs::prelude::PoseLibrary;

use crate::common;
use common::{
    absent_dir, assert_ran, edited_smoke_preset, empty_dir, gaitlab, learn_pose_1, nao, replay_of,
    smoke_preset, stand_pose,
};

#[test]
fn poses_learn_smoke_run_trains_and_writes_a_library_that_loads() {
    let out = absent_dir("poses");
    // Poses 2 and 8 of the smoke preset into `out`, summary as JSON.
    let learn = || {
        gaitlab()
            .args([
                "poses",
                "learn",
                "--preset",
                &smoke_preset(),
                "--pose",
                "2",
                "--pose",
                "8",
                "--json",
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap()
    };
    let status = learn();
    assert_ran(&status);
    let summary: serde_json::Value = serde_json::from_slice(&status.stdout).unwrap();
    let poses = summary["poses"].as_array().unwrap();
    assert_eq!(poses.len(), 2);
    for p in poses {
        for key in ["found", "iterations", "zmp_cm", "joint_deg"] {
            assert!(p.get(key).is_some(), "{key} missing in {p}");
        }
        assert_eq!(p["joint_deg"].as_object().unwrap().len(), 26);
    }
    // At least one gradient update happened: the metrics say so.
    let metrics = std::fs::read_to_string(out.join("pose-02/metrics.jsonl")).unwrap();
    let updates = metrics
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter_map(|v| v["updates"].as_u64())
        .max()
        .unwrap_or(0);
    assert!(updates > 0, "no gradient update in {metrics}");
    let lib = PoseLibrary::load(&out.join("poses.toml"), &nao()).unwrap();
    assert_eq!(
        lib.pose.iter().map(|p| p.id).collect::<Vec<_>>(),
        vec![2, 8]
    );
    assert!(out.join("fall/fall_module.safetensors").exists());
    assert!(out.join("pose-08/q_network.safetensors").exists());

    // The randomised check: every pose of the library, each trial counted.
    let robust = gaitlab()
        .args([
            "poses",
            "verify",
            "--trials",
            "2",
            "--min-held-pct",
            "0",
            "--json",
        ])
        .arg(out.join("poses.toml"))
        .output()
        .unwrap();
    assert_ran(&robust);
    let rows: serde_json::Value = serde_json::from_slice(&robust.stdout).unwrap();
    for r in rows.as_array().unwrap() {
        assert_eq!(
            (r["trials"].as_u64(), r["from_stand"].as_u64()),
            (Some(2), Some(1)),
            "{r}"
        );
        assert!(r["held"].as_u64().unwrap() <= 2, "{r}");
    }
    // Asked for more than the poses give, it fails and says which share it wanted.
    let strict = gaitlab()
        .args(["poses", "verify", "--trials", "2", "--min-held-pct", "100"])
        .arg(out.join("poses.toml"))
        .output()
        .unwrap();
    let held_all = rows.as_array().unwrap().iter().all(|r| r["held"] == 2);
    assert_eq!(strict.status.success(), held_all);

    // A learned pose is a gait too: held, under `eval`, its ZMP where the run left it.
    let held = gaitlab()
        .arg("eval")
        .arg(format!("pose:{}", out.join("pose-08").display()))
        .args([
            "--trials",
            "1",
            "--seconds",
            "1",
            "--perturb-deg",
            "0",
            "--json",
        ])
        .output()
        .unwrap();
    assert_ran(&held);
    let held: serde_json::Value = serde_json::from_slice(&held.stdout).unwrap();
    assert_eq!(held["summary"]["trials"], 1, "{held}");
    assert!(
        held["gait"].as_str().unwrap().starts_with("pose:"),
        "{held}"
    );
    // Its replay draws the pose's target on its foot: pose 8 is the left sole's
    // region 1.25-1.75 cm ahead of the sensors' centre, 0.5 cm wide each way.
    let page = out.join("pose-08.html");
    let view = gaitlab()
        .arg("view")
        .arg(format!("pose:{}", out.join("pose-08").display()))
        .args(["--seconds", "0.2", "--out"])
        .arg(&page)
        .output()
        .unwrap();
    assert_ran(&view);
    let page = std::fs::read_to_string(&page).unwrap();
    let replay = replay_of(&page);
    let target = &replay["target"];
    let centre = nao().fsr[0].centre().map(|v| v * 1000.0);
    let span = |k: &str| [0, 1].map(|i| target[k][i].as_f64().unwrap());
    let (x, y) = (span("x_mm"), span("y_mm"));
    assert_eq!(
        (target["id"].as_u64(), target["foot"].as_u64()),
        (Some(8), Some(0))
    );
    assert!(
        (x[0] - (centre[0] + 12.5)).abs() < 0.06 && (x[1] - (centre[0] + 17.5)).abs() < 0.06,
        "{target}"
    );
    assert!(
        (y[0] - (centre[1] - 2.5)).abs() < 0.06 && (y[1] - (centre[1] + 2.5)).abs() < 0.06,
        "{target}"
    );

    // The same command again resumes: the finished poses are read back, same summary.
    let again = learn();
    assert!(again.status.success());
    let again: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    assert_eq!(again["poses"], summary["poses"]);
    assert_eq!(summary["poses_read_back"], 0);
    assert_eq!(again["poses_read_back"], 2);

    // Another configuration in the same directory is refused, and nothing is overwritten.
    let before = std::fs::read_to_string(out.join("config.toml")).unwrap();
    let other = gaitlab()
        .args([
            "poses",
            "learn",
            "--preset",
            &smoke_preset(),
            "--steps",
            "77",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!other.status.success());
    assert!(String::from_utf8_lossy(&other.stderr).contains("another configuration"));
    assert_eq!(
        std::fs::read_to_string(out.join("config.toml")).unwrap(),
        before
    );
}

#[test]
fn bad_pose_numbers_and_presets_are_refused() {
    let out = gaitlab()
        .args(["poses", "learn", "--pose", "32", "--out", "/tmp/never"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--pose 32"));
    assert!(!Path::new("/tmp/never").exists());
    let out = gaitlab()
        .args(["poses", "learn", "--preset", "papr"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("papr"));
}

#[test]
fn a_missing_fall_module_is_refused_before_anything_is_written() {
    let dir = absent_dir("no-fall-module");
    let out = gaitlab()
        .args([
            "poses",
            "learn",
            "--pose",
            "1",
            "--fall-module",
            "/nonexistent/fall",
        ])
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--fall-module /nonexistent/fall"), "{err}");
    assert_eq!(
        err.matches("No such file").count(),
        1,
        "the cause is said once: {err}"
    );
    assert!(!dir.exists(), "nothing written at {}", dir.display());
}

#[test]
fn fall_build_smoke_run_writes_module_and_report() {
    let out = absent_dir("fall");
    let status = gaitlab()
        .args([
            "fall",
            "build",
            "--preset",
            &smoke_preset(),
            "--json",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_ran(&status);
    let report: serde_json::Value = serde_json::from_slice(&status.stdout).unwrap();
    assert!(report["samples"].as_u64().unwrap() >= 40);
    assert!(report["accuracy"].as_f64().unwrap() > 0.5);
    // train and test again from the files alone
    assert!(
        gaitlab()
            .args(["fall", "train", "--preset", &smoke_preset(), "--out"])
            .arg(&out)
            .status()
            .unwrap()
            .success()
    );
    assert!(
        gaitlab()
            .args(["fall", "test", "--preset", &smoke_preset(), "--out"])
            .arg(&out)
            .status()
            .unwrap()
            .success()
    );
}

#[test]
fn verify_refuses_a_corrupt_library() {
    let dir = absent_dir("verify");
    std::fs::create_dir_all(&dir).unwrap();
    let lib = dir.join("poses.toml");
    std::fs::write(
        &lib,
        "robot = \"NAO H25 V5\"\npreset = \"x\"\n[[pose]]\nid = 1\n",
    )
    .unwrap();
    let out = gaitlab()
        .args(["poses", "verify"])
        .arg(&lib)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("poses.toml") && err.contains("missing field"),
        "{err}"
    );
}

#[test]
fn a_pose_run_that_restarts_archives_each_attempt_and_spends_the_whole_budget() {
    let out = empty_dir("restarts");
    // Two module calls of 1 degree cannot carry the right foot's ZMP from StandInit to
    // the toe (pose 4), so every attempt fails and the run restarts twice.
    let preset = edited_smoke_preset(
        &out.join("restarts.toml"),
        &[
            (
                "[pose]\nmax_episode_steps = 30",
                "[pose]\nmax_episode_steps = 2",
            ),
            (
                "[pose_learning]\neval_every_steps = 50",
                "[pose_learning]\neval_every_steps = 50\nrestart_every_steps = 40",
            ),
        ],
    );
    let learn = || {
        gaitlab()
            .args(["poses", "learn", "--preset"])
            .arg(&preset)
            .args(["--pose", "4", "--json", "--out"])
            .arg(out.join("run"))
            .output()
            .unwrap()
    };
    let first = learn();
    assert_ran(&first);
    let summary: serde_json::Value = serde_json::from_slice(&first.stdout).unwrap();
    assert_eq!(summary["poses"][0]["found"], false);
    assert_eq!(summary["poses"][0]["iterations"], 120);
    let pose = out.join("run/pose-04");
    let mut seeds = Vec::new();
    for k in 1..=2 {
        let record: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(pose.join(format!("attempt-{k}/attempt.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(record["steps"], 40);
        assert!(pose.join(format!("attempt-{k}/metrics.jsonl")).is_file());
        seeds.push(record["seed"].as_u64().unwrap());
    }
    assert!(!pose.join("attempt-3").exists());
    assert_ne!(seeds[0], seeds[1], "each attempt has its own seed");
    assert!(pose.join("metrics.jsonl").is_file() && pose.join("result.json").is_file());
    // The curve runs over all three attempts: its last point is past the second restart.
    let files = gait_runs::level::metrics_files(&pose);
    assert_eq!(
        files.iter().map(|f| f.1).collect::<Vec<_>>(),
        vec![0, 40, 80]
    );
    // Run again: the finished pose is read back.
    let again = learn();
    assert!(again.status.success());
    let again: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    assert_eq!(again["poses"], summary["poses"]);
}

#[test]
fn the_direct_command_check_passes_a_region_around_the_zmp_and_fails_a_shifted_one() {
    use gait_runs::prelude::{PoseRegion, PoseTarget, Side};
    let robot = nao();
    let (_, preset) = gait_runs::preset::Preset::load("paper").unwrap();
    let mut world = gait_runs::prelude::World::new(&robot, preset.sim.clone()).unwrap();
    let stand = world.targets();
    let target = |x: [f64; 2], y: [f64; 2]| PoseTarget {
        id: 1,
        foot: Side::Right,
        region: PoseRegion { x_cm: x, y_cm: y },
        step: None,
        torso_cm: None,
        hand: None,
    };
    let check = |world: &mut gait_runs::prelude::World, t| {
        gait_runs::poses::verify_pose(world, &stand, t, 0.5, 2.0).unwrap()
    };
    let row = check(&mut world, target([-9.0, 9.0], [-9.0, 9.0]));
    assert!(row.passes() && row.stood);
    let [x, y] = row.zmp_cm.unwrap();
    let around = check(&mut world, target([x - 0.2, x + 0.2], [y - 0.2, y + 0.2]));
    assert!(around.passes(), "{around:?}");
    let ahead = check(&mut world, target([x - 0.2, x + 0.2], [y + 1.0, y + 1.5]));
    assert!(
        ahead.stood && !ahead.in_region && !ahead.passes(),
        "{ahead:?}"
    );
}

#[test]
fn greedy_checks_stop_at_their_own_limit() {
    let out = empty_dir("greedy-limit");
    let preset = edited_smoke_preset(
        &out.join("greedy.toml"),
        &[(
            "[pose_learning]\neval_every_steps = 50",
            "[pose_learning]\neval_every_steps = 50\ngreedy_max_steps = 3",
        )],
    );
    let run = gaitlab()
        .args(["poses", "learn", "--preset"])
        .arg(&preset)
        .args(["--pose", "4", "--out"])
        .arg(out.join("run"))
        .output()
        .unwrap();
    assert_ran(&run);
    // Three 1-degree moves cannot reach the toe: the last check ran its 3 calls, not
    // the 30 of a training episode.
    let result: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("run/pose-04/result.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(result["found"], false);
    assert_eq!(result["greedy_steps"], 3);
    let zero = std::fs::read_to_string(&preset)
        .unwrap()
        .replace("greedy_max_steps = 3", "greedy_max_steps = 0");
    std::fs::write(&preset, zero).unwrap();
    let refused = gaitlab()
        .args(["poses", "learn", "--preset"])
        .arg(&preset)
        .args(["--pose", "4", "--out"])
        .arg(out.join("other"))
        .output()
        .unwrap();
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("greedy_max_steps = 0"));
    assert!(
        !out.join("other").exists(),
        "nothing written for a bad preset"
    );
}

#[test]
fn a_run_directory_in_use_is_refused_and_kept() {
    let out = absent_dir("locked");
    // A run holds the directory from its start (it builds its fall module first) ...
    let mut first = learn_pose_1(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let lock = out.join(".gaitlab.lock");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while std::fs::read_to_string(&lock).map_or(true, |s| s.trim() != first.id().to_string()) {
        assert!(
            std::time::Instant::now() < deadline,
            "the first run never locked {}",
            out.display()
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    // ... so a second one, even of the same configuration, is refused by name.
    let second = learn_pose_1(&out).output().unwrap();
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(!second.status.success());
    let err = String::from_utf8_lossy(&second.stderr);
    assert!(
        err.contains("in use by another gaitlab process") && err.contains(&first.id().to_string()),
        "{err}"
    );
    // Once the holder is gone (killed, here), the directory resumes.
    assert_ran(&learn_pose_1(&out).output().unwrap());
}

#[test]
fn a_directory_gaitlab_did_not_create_is_refused_untouched() {
    let out = empty_dir("foreign");
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let run = learn_pose_1(&out).output().unwrap();
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("not a gaitlab run directory") && err.contains("notes.txt"),
        "{err}"
    );
    let mut left: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != ".gaitlab.lock")
        .collect();
    left.sort();
    assert_eq!(left, ["notes.txt"]);
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn settings_that_would_hang_or_exhaust_memory_are_refused_before_anything_is_written() {
    let dir = empty_dir("bounds");
    let cases: [(&str, (&str, &str), &str); 5] = [
        (
            "module-time",
            (
                "max_episode_steps = 30",
                "max_episode_steps = 30\nmodule_time_s = 1e9",
            ),
            "pose.module_time_s",
        ),
        (
            "settle",
            (
                "max_episode_steps = 30",
                "max_episode_steps = 30\nsettle_s = -1.0",
            ),
            "pose.settle_s",
        ),
        (
            "step",
            (
                "max_episode_steps = 30",
                "max_episode_steps = 30\nstep_deg = 0.0",
            ),
            "pose.step_deg",
        ),
        (
            "buffer",
            (
                "total_steps = 120",
                "total_steps = 120\nbuffer_capacity = 100000000000",
            ),
            "buffer_capacity",
        ),
        (
            "units",
            (
                "[dqn]\n",
                "[dqn.q_network]\nhidden_units = [100000000]\nhidden_activation = \"tanh\"\noutput_activation = \"linear\"\ninit = \"torch_default\"\n\n[dqn]\n",
            ),
            "hidden_units",
        ),
    ];
    for (name, edit, field) in cases {
        let preset = edited_smoke_preset(&dir.join(format!("{name}.toml")), &[edit]);
        let out = dir.join(name);
        let started = std::time::Instant::now();
        let run = gaitlab()
            .args(["poses", "learn", "--pose", "1", "--preset"])
            .arg(&preset)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(
            !run.status.success() && err.contains(field),
            "{name}: {err}"
        );
        assert!(
            started.elapsed().as_secs() < 30,
            "{name} took {:?}",
            started.elapsed()
        );
        assert!(!out.exists(), "{name}: {} was written", out.display());
    }
}

#[test]
fn an_action_time_longer_than_a_trial_is_refused() {
    let dir = empty_dir("long-action");
    let library = dir.join("poses.toml");
    PoseLibrary {
        robot: nao().name,
        preset: "test".into(),
        pose: vec![stand_pose(1)],
        mirrored: false,
    }
    .save(&library)
    .unwrap();
    let started = std::time::Instant::now();
    let run = gaitlab()
        .arg("eval")
        .arg(format!("poses:{}:1", library.display()))
        .args(["--action-time", "1e9", "--seconds", "1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        !run.status.success() && err.contains("--action-time"),
        "{err}"
    );
    assert!(started.elapsed().as_secs() < 30);
}

#[test]
fn a_pose_given_twice_is_refused_and_a_later_pose_joins_the_library() {
    let out = absent_dir("twice");
    let twice = gaitlab()
        .args(["poses", "learn", "--preset", &smoke_preset()])
        .args(["--pose", "1", "--pose", "1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!twice.status.success());
    let err = String::from_utf8_lossy(&twice.stderr);
    assert!(err.contains("--pose 1") && err.contains("twice"), "{err}");
    assert!(!out.exists());
    // Pose 1, then pose 2 into the same directory: the library holds both.
    assert_ran(&learn_pose_1(&out).output().unwrap());
    let second = gaitlab()
        .args([
            "poses",
            "learn",
            "--preset",
            &smoke_preset(),
            "--pose",
            "2",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_ran(&second);
    let lib = PoseLibrary::load(&out.join("poses.toml"), &nao()).unwrap();
    let ids: Vec<u8> = lib.pose.iter().map(|p| p.id).collect();
    assert_eq!(ids, [1, 2]);
}

#[test]
fn a_hand_out_of_range_is_named_as_an_opening_not_an_angle() {
    let dir = empty_dir("hand");
    let mut pose = stand_pose(1);
    pose.joint_deg.insert("LHand".into(), 5.0);
    let lib = dir.join("poses.toml");
    PoseLibrary {
        robot: nao().name,
        preset: "test".into(),
        pose: vec![pose],
        mirrored: false,
    }
    .save(&lib)
    .unwrap();
    let out = gaitlab()
        .args(["poses", "verify"])
        .arg(&lib)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("LHand = 5.000 is outside [0.000, 1.000] (an opening from 0 to 1)"),
        "{err}"
    );
}

#[test]
fn a_pose_begins_from_the_posture_of_another_found_pose() {
    let dir = empty_dir("start-from");
    let preset = edited_smoke_preset(
        &dir.join("start.toml"),
        &[(
            "[pose_learning]\n",
            "[pose_learning]\nstart_from = [{ pose = 2, from = 1 }]\n",
        )],
    );
    let learn = |out: &Path, poses: &[&str], library: Option<&Path>| {
        let mut cmd = gaitlab();
        cmd.args(["poses", "learn", "--preset"]).arg(&preset);
        for p in poses {
            cmd.args(["--pose", p]);
        }
        if let Some(lib) = library {
            cmd.arg("--start-poses").arg(lib);
        }
        cmd.arg("--out").arg(out).output().unwrap()
    };
    // Pose 1 nowhere: refused before anything is written.
    let out = dir.join("run");
    let refused = learn(&out, &["2"], None);
    assert!(!refused.status.success());
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        err.contains("start_from") && err.contains("pose 1") && err.contains("--start-poses"),
        "{err}"
    );
    assert!(!out.exists());
    // From a library whose pose 1 is StandInit with the knees bent 10° more: pose 2's
    // folder records that posture.
    let library = |knee_deg: f64, file: &str| {
        let mut pose = stand_pose(1);
        for knee in ["LKneePitch", "RKneePitch"] {
            *pose.joint_deg.get_mut(knee).unwrap() += knee_deg;
        }
        let lib = PoseLibrary {
            robot: nao().name,
            preset: "test".into(),
            pose: vec![pose],
            mirrored: false,
        };
        let path = dir.join(file);
        lib.save(&path).unwrap();
        path
    };
    let bent = library(10.0, "bent.toml");
    assert_ran(&learn(&out, &["2"], Some(&bent)));
    let start_file = out.join("pose-02/start.json");
    let recorded = std::fs::read_to_string(&start_file).unwrap();
    let start: serde_json::Value = serde_json::from_str(&recorded).unwrap();
    assert_eq!(start["from"], 1);
    let stand_knee = stand_pose(1).joint_deg["LKneePitch"];
    let knee = start["joint_deg"]["LKneePitch"].as_f64().unwrap();
    assert!((knee - stand_knee - 10.0).abs() < 1e-9, "{recorded}");
    // Again without the library: the pose goes on from what it recorded.
    assert_ran(&learn(&out, &["2"], None));
    // Again with another posture of pose 1: refused, naming the record, which stays.
    let other = learn(&out, &["2"], Some(&library(20.0, "deeper.toml")));
    assert!(!other.status.success());
    let err = String::from_utf8_lossy(&other.stderr);
    assert!(err.contains("pose-02/start.json"), "{err}");
    assert_eq!(std::fs::read_to_string(&start_file).unwrap(), recorded);
    // Both in one run: pose 2 waits for this run's pose 1 and begins from it if it is
    // found; if not, pose 2 is not learned, and the run says so.
    let both = dir.join("both");
    let run = learn(&both, &["1", "2"], None);
    assert_ran(&run);
    let read = |file: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(both.join(file)).unwrap()).unwrap()
    };
    let one = read("pose-01/result.json");
    let summary = read("summary.json");
    if one["found"] == true {
        assert_eq!(read("pose-02/start.json")["joint_deg"], one["joint_deg"]);
        assert!(summary.get("skipped").is_none(), "{summary}");
    } else {
        assert_eq!(
            summary["skipped"],
            serde_json::json!([{ "pose": 2, "from": 1 }])
        );
        let text = String::from_utf8_lossy(&run.stdout);
        assert!(text.contains("Pose 2 was not learned"), "{text}");
        assert!(!both.join("pose-02").exists());
    }
}
