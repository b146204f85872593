//! `gaitlab activity learn`: a level-2 activity beyond walking forward, its run
//! directory, and `eval`/`view` of it measuring that activity.

use std::path::{Path, PathBuf};

use gait_runs::prelude::PoseLibrary;

use crate::common;
use common::{absent_dir, assert_ran, empty_dir, gaitlab, joint, nao, stand_pose};

/// A preset over the gait smoke preset with a short turn and walk backward.
fn activity_preset(dir: &Path) -> PathBuf {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/smoke_gait.toml");
    extending(
        dir.join("activities.toml"),
        &base,
        "\n[activity.turn_left]\ngoal_turn_deg = 90.0\nprogress_per_deg = 1.0\nmax_episode_s = 1.0\n\n[activity.walk_backward]\ngoal_distance_m = 0.3\nmax_episode_s = 1.0\n",
    )
}

/// Writes the preset `path`: `base` with `tables` laid over it.
fn extending(path: PathBuf, base: &Path, tables: &str) -> PathBuf {
    let text = format!("extends = {:?}\n{tables}", base.display().to_string());
    std::fs::write(&path, text).unwrap();
    path
}

/// A library of StandInit (pose 1) and pose `id` at the servo targets `targets`,
/// saved as `dir/file`.
fn stand_and(dir: &Path, file: &str, id: u8, targets: &gait_runs::prelude::Joints<f64>) -> PathBuf {
    let path = dir.join(file);
    save_library(&path, vec![stand_pose(1), pose_at(id, targets)]);
    path
}

/// Pose `id` of a test library at the servo targets `targets`.
fn pose_at(id: u8, targets: &gait_runs::prelude::Joints<f64>) -> gait_runs::prelude::LibraryPose {
    gait_runs::prelude::LibraryPose {
        joint_deg: gait_runs::prelude::LibraryPose::joint_deg_from(&nao(), targets),
        ..stand_pose(id)
    }
}

/// Saves a test library of the NAO holding `pose` as `path`.
fn save_library(path: &Path, pose: Vec<gait_runs::prelude::LibraryPose>) {
    let lib = PoseLibrary {
        robot: nao().name.clone(),
        preset: "test".into(),
        pose,
        mirrored: false,
    };
    lib.save(path).unwrap();
}

/// Two standing poses (StandInit, and StandInit with the left ankle pitched 2°).
fn two_poses(dir: &Path) -> PathBuf {
    let mut t = nao().stand_init;
    t[joint("LAnklePitch")] += 2f64.to_radians();
    stand_and(dir, "poses.toml", 2, &t)
}

/// `activity learn NAME --steps STEPS` of `lib` with `preset` into `out`.
fn learn(name: &str, steps: &str, lib: &Path, preset: &Path, out: &Path) -> std::process::Command {
    let mut c = gaitlab();
    c.args(["activity", "learn", name, "--steps", steps, "--poses"])
        .arg(lib)
        .arg("--preset")
        .arg(preset)
        .arg("--out")
        .arg(out);
    c
}

/// `activity learn NAME --json` into `out`, `steps` steps; its summary.
fn learn_json(out: &Path, preset: &Path, lib: &Path, name: &str, steps: &str) -> serde_json::Value {
    let run = learn(name, steps, lib, preset, out)
        .args(["--robust-trials", "1", "--json"])
        .output()
        .unwrap();
    json_of(&run)
}

/// The rows of `eval activity:DIR --trials 2 --seconds 1 --json`.
fn eval_rows(dir: &Path) -> serde_json::Value {
    let run = gaitlab()
        .arg("eval")
        .arg(format!("activity:{}", dir.display()))
        .args(["--trials", "2", "--seconds", "1", "--json"])
        .output()
        .unwrap();
    json_of(&run)["rows"].clone()
}

/// `activity learn NAME` into `out`, which must be refused (exit code 1) with
/// nothing written; its error.
fn refused_learn(name: &str, lib: &Path, preset: &Path, out: &Path) -> String {
    let run = learn(name, "60", lib, preset, out).output().unwrap();
    assert_eq!(run.status.code(), Some(1));
    assert!(!out.exists(), "{} was written", out.display());
    String::from_utf8_lossy(&run.stderr).into_owned()
}

fn json_of(out: &std::process::Output) -> serde_json::Value {
    assert_ran(out);
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn a_turn_is_learned_and_its_trials_measure_the_turn() {
    let dir = empty_dir("activity-turn");
    let (preset, lib) = (activity_preset(&dir), two_poses(&dir));
    let out = dir.join("turn");
    let summary = learn_json(&out, &preset, &lib, "turn_left", "60");
    assert_eq!(summary["activity"], "turn_left");
    assert_eq!(
        (summary["goal"].as_f64(), summary["goal_unit"].as_str()),
        (Some(90.0), Some("deg"))
    );
    assert_eq!(summary["drift_limit_m"].as_f64(), Some(0.1));
    assert_eq!(summary["trials"]["trials"], 10);
    // Standing poses do not turn a quarter in a second.
    assert_eq!(summary["trials"]["reached_goal"], 0);
    assert_eq!(
        summary["trials"]["goal_speed_cm_s"],
        serde_json::Value::Null
    );
    assert!(summary["trials"]["mean_turned_deg"].as_f64().unwrap().abs() < 10.0);
    for f in [
        "summary.json",
        "trials.json",
        "trials_robust.json",
        "replay.html",
        "walker/walker_run.json",
        "poses.toml",
        "config.toml",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // The same command again reads the finished run back.
    let again = learn_json(&out, &preset, &lib, "turn_left", "60");
    assert_eq!(again["trials"], summary["trials"]);

    // `eval activity:DIR` measures the turn: its angle, its drift, each trial ending at
    // the goal; `walker:DIR/walker` is the same gait.
    let gait = format!("activity:{}", out.display());
    let eval = |gait: &str| {
        let run = gaitlab()
            .args([
                "eval",
                gait,
                "--trials",
                "2",
                "--seconds",
                "1",
                "--json",
                "--preset",
            ])
            .arg(&preset)
            .output()
            .unwrap();
        json_of(&run)
    };
    let report = eval(&gait);
    assert_eq!(report["gait"], gait.as_str());
    assert_eq!(report["config"]["activity"], "turn_left");
    assert_eq!(report["config"]["stop_at_goal"], true);
    assert_eq!(report["config"]["goal_turn_deg"].as_f64(), Some(90.0));
    for row in report["rows"].as_array().unwrap() {
        // Each row names the library poses the walker chose, one per 0.15 s action of
        // the 1 s trial.
        let poses = row["poses"].as_array().unwrap();
        assert_eq!(poses.len(), 7, "{row}");
        assert!(poses.iter().all(|p| [1, 2].contains(&p.as_u64().unwrap())));
        let drift = row["max_drift_m"].as_f64().unwrap();
        assert!(
            (0.0..0.05).contains(&drift),
            "a standing robot's feet drift {drift} m"
        );
        assert!(row["turned_deg"].as_f64().unwrap().abs() < 10.0);
    }
    let as_walker = eval(&format!("walker:{}", out.join("walker").display()));
    assert_eq!(as_walker["config"], report["config"]);
    assert_eq!(as_walker["rows"], report["rows"]);

    let page = dir.join("turn.html");
    let view = gaitlab()
        .args(["view", &gait, "--seconds", "1", "--preset"])
        .arg(&preset)
        .arg("--out")
        .arg(&page)
        .output()
        .unwrap();
    assert_ran(&view);
    let printed = String::from_utf8_lossy(&view.stdout);
    assert!(
        printed.contains("turned") && printed.contains("the feet within"),
        "{printed}"
    );
}

#[test]
fn a_ramped_activity_is_run_with_the_ramp_it_learned_with() {
    let dir = empty_dir("activity-ramp");
    let preset = extending(
        dir.join("ramp.toml"),
        &activity_preset(&dir),
        "\n[activity.turn_left]\naction_ramp_s = 0.1\n",
    );
    // Two poses away from StandInit, so that the first action moves the servos
    // whichever the walker picks.
    let knee_bent = |id: u8, name: &str| {
        let mut t = nao().stand_init;
        t[joint(name)] += 10f64.to_radians();
        pose_at(id, &t)
    };
    let lib = dir.join("poses.toml");
    save_library(
        &lib,
        vec![knee_bent(1, "LKneePitch"), knee_bent(2, "RKneePitch")],
    );
    let out = dir.join("turn");
    learn_json(&out, &preset, &lib, "turn_left", "60");
    let run_file = out.join("walker/walker_run.json");
    let mut run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&run_file).unwrap()).unwrap();
    assert_eq!(run["task"]["action_ramp_s"].as_f64(), Some(0.1));
    let ramped = eval_rows(&out);
    let commanded = ramped[0]["poses"].as_array().unwrap();
    assert_eq!(eval_rows(&out), ramped);
    // The same network with the ramp taken out of its settings acts otherwise.
    run["task"].as_object_mut().unwrap().remove("action_ramp_s");
    std::fs::write(&run_file, serde_json::to_string(&run).unwrap()).unwrap();
    let at_once = eval_rows(&out);
    assert_eq!(
        at_once[0]["poses"].as_array().unwrap().len(),
        commanded.len()
    );
    assert_ne!(at_once, ramped);
}

#[test]
fn a_turn_that_observes_its_drift_is_run_and_mirrored_with_it() {
    let dir = empty_dir("activity-drift-seen");
    let preset = extending(
        dir.join("drift.toml"),
        &activity_preset(&dir),
        "\n[activity.turn_left]\nobserve_drift = true\n",
    );
    let lib = two_poses(&dir);
    let left = dir.join("turn_left");
    learn_json(&left, &preset, &lib, "turn_left", "60");
    let run: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(left.join("walker/walker_run.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(run["task"]["observe_drift"], true);
    // Its gait feeds the network the 21 values it learned with, the same each time,
    // and so does its mirror image's.
    let seen = eval_rows(&left);
    assert_eq!(seen.as_array().unwrap().len(), 2);
    assert_eq!(eval_rows(&left), seen);
    let right = dir.join("turn_right");
    let summary = json_of(&mirror_run(&left, &right, &preset));
    assert_eq!(summary["activity"], "turn_right");
    assert_eq!(eval_rows(&right).as_array().unwrap().len(), 2);
    // Its settings without the drift observe 17 values: refused, not run.
    let run_file = left.join("walker/walker_run.json");
    let mut run = run;
    run["task"].as_object_mut().unwrap().remove("observe_drift");
    std::fs::write(&run_file, serde_json::to_string(&run).unwrap()).unwrap();
    let refused = gaitlab()
        .arg("eval")
        .arg(format!("activity:{}", left.display()))
        .args(["--trials", "1", "--seconds", "1"])
        .output()
        .unwrap();
    assert_eq!(refused.status.code(), Some(1));
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        err.contains("the network reads 21 values but its task observes 17"),
        "{err}"
    );
}

#[test]
fn a_turn_of_listed_poses_commands_only_those_and_so_does_its_mirror_image() {
    let dir = empty_dir("activity-listed-poses");
    let preset = extending(
        dir.join("listed.toml"),
        &activity_preset(&dir),
        "\n[activity.turn_left]\nposes = [2]\n",
    );
    let lib = two_poses(&dir);
    let left = dir.join("turn_left");
    learn_json(&left, &preset, &lib, "turn_left", "60");
    let commanded = |dir: &Path| -> Vec<u64> {
        let rows = eval_rows(dir);
        let mut ids: Vec<u64> = rows
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|r| r["poses"].as_array().unwrap().clone())
            .map(|p| p.as_u64().unwrap())
            .collect();
        ids.dedup();
        ids
    };
    // Pose 1, StandInit, is in the library but not in the list: never commanded.
    assert_eq!(commanded(&left), [2]);
    let right = dir.join("turn_right");
    mirror_run(&left, &right, &preset);
    assert_eq!(commanded(&right), [2]);
    // The same network told to list pose 1 alone commands pose 1 alone: it is the
    // list, not what the network learned, that leaves the other pose out.
    let run_file = left.join("walker/walker_run.json");
    let mut run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&run_file).unwrap()).unwrap();
    assert_eq!(run["task"]["poses"], serde_json::json!([2]));
    run["task"]["poses"] = serde_json::json!([1]);
    std::fs::write(&run_file, serde_json::to_string(&run).unwrap()).unwrap();
    assert_eq!(commanded(&left), [1]);
}

#[test]
fn a_walk_backward_counts_the_distance_behind() {
    let dir = empty_dir("activity-backward");
    let (preset, lib) = (activity_preset(&dir), two_poses(&dir));
    let out = dir.join("back");
    let summary = learn_json(&out, &preset, &lib, "walk_backward", "40");
    assert_eq!(summary["activity"], "walk_backward");
    assert_eq!(
        (summary["goal"].as_f64(), summary["goal_unit"].as_str()),
        (Some(0.3), Some("m"))
    );
    assert_eq!(summary["drift_limit_m"], serde_json::Value::Null);
    let trials: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("trials.json")).unwrap()).unwrap();
    assert_eq!(trials["config"]["activity"], "walk_backward");
    assert_eq!(trials["config"]["goal_distance_m"].as_f64(), Some(0.3));
    assert_eq!(trials["summary"]["reached_goal"], 0);
}

#[test]
fn bad_activities_are_refused_before_anything_is_written() {
    let dir = empty_dir("activity-refused");
    let (preset, lib) = (activity_preset(&dir), two_poses(&dir));
    let refused = |name: &str, preset: &str, expect: &[&str]| {
        let out = absent_dir(&format!("activity-refused-{name}"));
        let run = gaitlab()
            .args(["activity", "learn", name, "--poses"])
            .arg(&lib)
            .args(["--preset", preset, "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(run.status.code(), Some(1));
        let err = String::from_utf8_lossy(&run.stderr);
        for e in expect {
            assert!(err.contains(e), "{e:?} not in: {err}");
        }
        assert!(!out.exists(), "{name}: {} was written", out.display());
    };
    let preset = preset.display().to_string();
    refused("moonwalk", &preset, &["moonwalk", "turn_left, turn_right"]);
    refused("walk_forward", &preset, &["[activity.walk_forward]"]);
    // The preset has no side step.
    refused("side_left", &preset, &["[activity.side_left]", "turn_left"]);

    // A preset whose activity table is wrong names the table and the field.
    let bad = dir.join("bad.toml");
    extending(
        bad.clone(),
        Path::new(&preset),
        "[activity.turn_right]\ngoal_turn_deg = 400.0\n",
    );
    refused(
        "turn_right",
        &bad.display().to_string(),
        &["activity.turn_right", "goal_turn_deg", "400"],
    );
    let unknown = dir.join("unknown.toml");
    extending(unknown.clone(), Path::new(&preset), "[activity.moonwalk]\n");
    refused(
        "turn_left",
        &unknown.display().to_string(),
        &["activity.moonwalk", "is not an activity"],
    );

    // `activity:DIR` of a directory without a learned activity is refused by name.
    let run = gaitlab()
        .args([
            "eval",
            &format!("activity:{}", dir.display()),
            "--trials",
            "1",
        ])
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("holds no learned activity"), "{err}");
}

#[test]
fn steps_99999999999999_are_refused_before_the_run_directory_is_written() {
    let dir = empty_dir("huge-steps");
    let (preset, lib) = (activity_preset(&dir), two_poses(&dir));
    let commands: [&[&str]; 3] = [
        &["poses", "learn", "--pose", "1"],
        &["walk", "learn", "--robust-trials", "1", "--poses"],
        &[
            "activity",
            "learn",
            "turn_left",
            "--robust-trials",
            "1",
            "--poses",
        ],
    ];
    for command in commands {
        let out = dir.join(command[0]);
        let run = |steps: &str| {
            let mut c = gaitlab();
            c.args(command);
            if command[0] != "poses" {
                c.arg(&lib);
            }
            c.arg("--preset")
                .arg(&preset)
                .args(["--steps", steps, "--out"])
                .arg(&out)
                .output()
                .unwrap()
        };
        let refused = run("99999999999999");
        assert_eq!(refused.status.code(), Some(1), "{command:?}");
        let err = String::from_utf8_lossy(&refused.stderr);
        assert!(
            err.contains("--steps 99999999999999") && err.contains("total_steps"),
            "{command:?}: {err}"
        );
        assert!(!out.exists(), "{command:?}: {} was written", out.display());
        if command[0] == "activity" {
            // The directory was not claimed: the corrected command runs there.
            assert_ran(&run("60"));
        }
    }
}

/// `activity mirror FROM --out OUT --json`.
fn mirror_run(from: &Path, out: &Path, preset: &Path) -> std::process::Output {
    gaitlab()
        .args(["activity", "mirror"])
        .arg(from)
        .args(["--robust-trials", "1", "--json", "--out"])
        .arg(out)
        .arg("--preset")
        .arg(preset)
        .output()
        .unwrap()
}

#[test]
fn a_learned_turn_mirrors_into_the_other_turn() {
    let dir = empty_dir("activity-mirror");
    let preset = activity_preset(&dir);
    // A lopsided second pose: the left ankle pitched, the left hip rolled out.
    let mut t = nao().stand_init;
    t[joint("LAnklePitch")] += 2f64.to_radians();
    t[joint("LHipRoll")] += 3f64.to_radians();
    let lib = stand_and(&dir, "poses.toml", 2, &t);
    let left = dir.join("turn_left");
    let learned = learn_json(&left, &preset, &lib, "turn_left", "60");

    let right = dir.join("turn_right");
    let summary = json_of(&mirror_run(&left, &right, &preset));
    assert_eq!(summary["activity"], "turn_right");
    assert_eq!(summary["mirror_of"], left.display().to_string().as_str());
    assert_eq!(summary["goal"].as_f64(), Some(90.0));
    assert_eq!(summary["trials"]["trials"], 10);
    // Its learning figures are the original's.
    for k in ["env_steps", "poses_used", "iterations_to_converge"] {
        assert_eq!(summary[k], learned[k], "{k}");
    }
    for f in [
        "summary.json",
        "trials.json",
        "trials_robust.json",
        "replay.html",
        "walker/walker_run.json",
        "walker/walker.safetensors",
        "poses.toml",
        "config.toml",
    ] {
        assert!(right.join(f).is_file(), "{f} missing");
    }
    // Its poses are the mirror images of the original's, ids kept.
    let robot = nao();
    let mirrored = PoseLibrary::load(&right.join("poses.toml"), &robot).unwrap();
    let original = PoseLibrary::load(&left.join("poses.toml"), &robot).unwrap();
    assert!(mirrored.mirrored && !original.mirrored);
    let (m, o) = (mirrored.get(2).unwrap(), original.get(2).unwrap());
    assert_eq!(m.joint_deg["RAnklePitch"], o.joint_deg["LAnklePitch"]);
    assert_eq!(m.joint_deg["LAnklePitch"], o.joint_deg["RAnklePitch"]);
    assert_eq!(m.joint_deg["RHipRoll"], -o.joint_deg["LHipRoll"]);
    assert!(o.joint_deg["LHipRoll"] > 2.9);

    // `eval activity:DIR` measures it as a right turn.
    let run = gaitlab()
        .args(["eval", &format!("activity:{}", right.display())])
        .args(["--trials", "1", "--seconds", "1", "--json", "--preset"])
        .arg(&preset)
        .output()
        .unwrap();
    assert_eq!(json_of(&run)["config"]["activity"], "turn_right");

    // The mirror image of the mirror image is the original turn, on its own poses.
    let back = dir.join("back");
    let twice = json_of(&mirror_run(&right, &back, &preset));
    assert_eq!(twice["activity"], "turn_left");
    let again = PoseLibrary::load(&back.join("poses.toml"), &robot).unwrap();
    assert!(!again.mirrored);
    for (a, b) in again.pose.iter().zip(&original.pose) {
        for (name, v) in &b.joint_deg {
            assert!((a.joint_deg[name] - v).abs() < 1e-3, "{name}");
        }
    }

    // A turn learned with training episodes that start where the mirrored turn
    // left the robot; a start directory without an activity is refused by its field
    // before anything is written.
    let banked = extending(
        dir.join("banked.toml"),
        &preset,
        &format!(
            "[walk_learning]\ntrain_start_from = [{:?}]\ntrain_start_from_share = 1.0\n",
            right.display().to_string()
        ),
    );
    let from_right = dir.join("from_right");
    let summary = learn_json(&from_right, &banked, &lib, "turn_left", "60");
    assert_eq!(summary["env_steps"], 60);
    assert!(
        std::fs::read_to_string(from_right.join("config.toml"))
            .unwrap()
            .contains("train_start_from")
    );
    let missing = extending(
        dir.join("missing.toml"),
        &preset,
        "[walk_learning]\ntrain_start_from = [\"/nonexistent/turn\"]\n",
    );
    let err = refused_learn("turn_left", &lib, &missing, &dir.join("never"));
    assert!(
        err.contains("walk_learning.train_start_from[0]") && err.contains("/nonexistent/turn"),
        "{err}"
    );

    // A directory without a learned activity is refused by name, and a run
    // directory of something else is not written over.
    let nothing = absent_dir("activity-mirror-nothing");
    std::fs::create_dir_all(&nothing).unwrap();
    let run = mirror_run(&nothing, &dir.join("none"), &preset);
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("holds no learned activity"), "{err}");
    assert!(!dir.join("none").exists());
    let before = std::fs::read(left.join("summary.json")).unwrap();
    let run = mirror_run(&right, &left, &preset);
    assert_eq!(
        run.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert_eq!(std::fs::read(left.join("summary.json")).unwrap(), before);
}

/// `activity learn NAME` of the smoke activities into `dir/NAME`, `steps` steps.
fn learn_activity(dir: &Path, preset: &Path, lib: &Path, name: &str, steps: &str) {
    learn_json(&dir.join(name), preset, lib, name, steps);
}

/// The learned task's environment on the NAO in the default simulation, falls by
/// ground truth, its starts perturbed by up to `perturb_deg`.
fn task_env(task: &gait_runs::goto::LearnedTask, perturb_deg: f64) -> gait_runs::goto::GotoEnv {
    task.env(
        &nao(),
        &gait_runs::prelude::SimConfig::default(),
        gait_runs::prelude::FallDetection::GroundTruth,
        perturb_deg,
    )
    .unwrap()
}

#[test]
fn a_goto_task_acts_with_the_activities_and_its_trials_place_markers() {
    let dir = empty_dir("activity-goto");
    let (preset, lib) = (activity_preset(&dir), two_poses(&dir));
    let activities = dir.join("activities");
    learn_activity(&activities, &preset, &lib, "turn_left", "30");
    learn_activity(&activities, &preset, &lib, "walk_backward", "30");
    let task_preset = dir.join("goto.toml");
    extending(
        task_preset.clone(),
        &preset,
        "[goto]\nactivities = [\"turn_left\", \"walk_backward\"]\ntotal_steps = 12\neval_every_steps = 6\ncheck_markers = 2\nmax_episode_s = 3.0\n",
    );
    let out = dir.join("goto");
    // Learned from the test's folder with relative paths; run below from another.
    let learn = gaitlab()
        .args([
            "task",
            "learn",
            "goto",
            "--trials",
            "2",
            "--json",
            "--activities",
            "activities",
        ])
        .arg("--preset")
        .arg(&task_preset)
        .args(["--out", "goto"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(!std::env::current_dir().unwrap().starts_with(&*dir));
    let summary = json_of(&learn);
    assert_eq!(
        summary["actions"],
        serde_json::json!(["turn_left", "walk_backward"])
    );
    assert_eq!(summary["env_steps"], 12);
    assert_eq!(summary["trials"]["trials"], 2);
    for f in [
        "summary.json",
        "trials.json",
        "replay.html",
        "task/task_run.json",
        "task/task.safetensors",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // The replay draws trial 0's marker.
    let page = std::fs::read_to_string(out.join("replay.html")).unwrap();
    let replay = common::replay_of(&page);
    let marker = &replay["marker"];
    assert!(
        marker["xy_mm"].is_array() && marker["heading_deg"].is_number(),
        "{marker}"
    );

    // `eval task:DIR`: each trial a marker 0.5-2 m away, judged by ground truth; the
    // same seed gives the same trials.
    let eval = || {
        let run = gaitlab()
            .args([
                "eval",
                &format!("task:{}", out.display()),
                "--trials",
                "2",
                "--json",
            ])
            .output()
            .unwrap();
        json_of(&run)
    };
    let report = eval();
    assert_eq!(report, eval());
    for row in report["rows"].as_array().unwrap() {
        let m = &row["marker_m"];
        let d = m[0].as_f64().unwrap().hypot(m[1].as_f64().unwrap());
        assert!((0.5..=2.0).contains(&d), "marker {d} m away");
        assert!(row["time_s"].as_f64().unwrap() <= 3.0 + 1.3);
        let ran = row["activities"].as_array().unwrap();
        assert!(
            ran.iter().all(|a| a == "turn_left" || a == "walk_backward"),
            "{ran:?}"
        );
        // A robot that never left its start is about as far from the marker as it was.
        if !row["success"].as_bool().unwrap() {
            assert!(row["final_distance_m"].as_f64().unwrap() > 0.1);
        }
    }

    // The task's environment keeps the contract every level keeps.
    let task = gait_runs::goto::LearnedTask::load(&out).unwrap();
    let mut env = task_env(&task, 2.0);
    gait_runs::prelude::check_env(&mut env, 3, 8).unwrap();
    // It stops once it believes it is within the reach less the margin: with a reach
    // past every marker the first action arrives, and with a margin it does not.
    let first_step = |reach_m: f64, stop_margin_m: f64| {
        let mut task = gait_runs::goto::LearnedTask::load(&out).unwrap();
        task.file.config.marker_distance_m = [0.5, 0.6];
        task.file.config.reach_m = reach_m;
        task.file.config.heading_tolerance_deg = 180.0;
        task.file.config.stop_margin_m = stop_margin_m;
        let mut env = task_env(&task, 0.0);
        gait_runs::prelude::Env::reset(&mut env, Some(7)).unwrap();
        gait_runs::prelude::Env::step(&mut env, 0).unwrap()
    };
    let wide = first_step(1.0, 0.0);
    assert!(wide.info.distance_m > 0.1, "{:?}", wide.info);
    assert!(wide.terminated && wide.info.reached, "{:?}", wide.info);
    let narrow = first_step(1.0, 0.9);
    assert!(
        !narrow.terminated && !narrow.info.reached,
        "{:?}",
        narrow.info
    );

    // With `settle_s`, an action that changes the activity first holds StandInit that
    // long, and its time cost counts the hold; one that repeats the last goes on at once.
    let mut task = gait_runs::goto::LearnedTask::load(&out).unwrap();
    task.file.config.settle_s = 0.5;
    task.file.config.max_episode_s = 10.0;
    task.file.config.reach_m = 0.01;
    let mut env = task_env(&task, 0.0);
    let stand = nao().stand_init;
    // A step, and how many of its first frames (one each 20 ms) hold StandInit.
    let step = |env: &mut gait_runs::goto::GotoEnv, action: usize| {
        let (mut held, mut holding) = (0, true);
        let step = env
            .step_observed(action, &mut |w, _| {
                let t = w.targets();
                holding = holding && t.ids().all(|j| (t[j] - stand[j]).abs() < 1e-12);
                held += usize::from(holding);
            })
            .unwrap();
        (step, held)
    };
    gait_runs::prelude::Env::reset(&mut env, Some(7)).unwrap();
    let (first, _) = step(&mut env, 0);
    assert!(!first.done(), "{:?}", first.info);
    assert!((first.info.time_s - 1.2).abs() < 0.02, "{:?}", first.info);
    let (again, _) = step(&mut env, 0);
    assert!(!again.done(), "{:?}", again.info);
    assert!((again.info.time_s - first.info.time_s - 1.2).abs() < 0.02);
    let (other, held) = step(&mut env, 1);
    assert!(held >= 25, "held StandInit {held} frames: {:?}", other.info);
    assert!((other.info.time_s - again.info.time_s - 1.7).abs() < 0.02);
    let time_cost =
        |s: &gait_runs::prelude::Step<gait_runs::goto::GotoInfo>| s.reward.term("time").unwrap();
    assert!((time_cost(&other) / time_cost(&again) - 1.7 / 1.2).abs() < 1e-5);
    // With `resettle_after_s`, an activity that has run that long since it began holds
    // StandInit again before it goes on, and runs on from there.
    task.file.config.resettle_after_s = 2.4;
    let mut env = task_env(&task, 0.0);
    gait_runs::prelude::Env::reset(&mut env, Some(7)).unwrap();
    let mut before = 0.0;
    for (k, took) in [1.2, 1.2, 1.7, 1.2].into_iter().enumerate() {
        let (s, held) = step(&mut env, 0);
        assert!(!s.done(), "action {k}: {:?}", s.info);
        assert!(
            (s.info.time_s - before - took).abs() < 0.02,
            "action {k} took {} s: {:?}",
            s.info.time_s - before,
            s.info
        );
        if took > 1.2 {
            assert!(held >= 25, "action {k} held StandInit {held} frames");
        }
        before = s.info.time_s;
    }

    // The task records its activities by content: read back as it is, refused once
    // an activity it acts with has changed, naming them.
    let again = || {
        gaitlab()
            .args(["task", "learn", "goto", "--trials", "2", "--activities"])
            .arg(&activities)
            .arg("--preset")
            .arg(&task_preset)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    assert_ran(&again());
    let run_file = activities.join("walk_backward/walker/walker_run.json");
    let text = std::fs::read_to_string(&run_file).unwrap();
    std::fs::write(&run_file, format!("{text}\n")).unwrap();
    let changed = again();
    std::fs::write(&run_file, &text).unwrap();
    assert_eq!(changed.status.code(), Some(1));
    let err = String::from_utf8_lossy(&changed.stderr);
    assert!(err.contains("activities differs"), "{err}");
    assert_ran(&again());

    // A missing activity is named before anything is written.
    let refused = gaitlab()
        .args(["task", "learn", "goto", "--activities"])
        .arg(&activities)
        .arg("--preset")
        .arg(&preset)
        .arg("--out")
        .arg(dir.join("refused"))
        .output()
        .unwrap();
    assert_eq!(refused.status.code(), Some(1));
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        err.contains("walk_forward") && err.contains("activity learn"),
        "{err}"
    );
    assert!(!dir.join("refused").exists());
    // So is a bad setting of the task.
    let bad = dir.join("bad.toml");
    extending(bad.clone(), &task_preset, "[goto]\noption_s = 0.0\n");
    let refused = gaitlab()
        .args(["task", "learn", "goto", "--activities"])
        .arg(&activities)
        .arg("--preset")
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(refused.status.code(), Some(1));
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(err.contains("goto.option_s") && err.contains('0'), "{err}");
    // And a budget its learner refuses, or none, given as --steps.
    for (steps, says) in [("99999999999999", "total_steps"), ("0", "at least one")] {
        let out = dir.join(format!("steps-{steps}"));
        let refused = gaitlab()
            .args(["task", "learn", "goto", "--activities"])
            .arg(&activities)
            .arg("--preset")
            .arg(&task_preset)
            .args(["--steps", steps, "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(refused.status.code(), Some(1), "--steps {steps}");
        let err = String::from_utf8_lossy(&refused.stderr);
        assert!(
            err.contains(&format!("--steps {steps}")) && err.contains(says),
            "{err}"
        );
        assert!(
            !out.exists(),
            "--steps {steps}: {} was written",
            out.display()
        );
    }
}

#[test]
fn a_reproduction_that_asks_learns_the_activities_and_the_task_and_reports_them() {
    let dir = empty_dir("activity-reproduce");
    let preset = activity_preset(&dir);
    let asks = dir.join("reproduce.toml");
    extending(
        asks.clone(),
        &preset,
        "[reproduce]\nactivities = true\nmirrored = [\"turn_right\"]\n[activity.turn_right]\ngoal_turn_deg = 90.0\nprogress_per_deg = 1.0\nmax_episode_s = 1.0\n[goto]\nactivities = [\"turn_left\", \"walk_backward\"]\ntotal_steps = 6\neval_every_steps = 6\ncheck_markers = 1\nmax_episode_s = 2.0\nsettle_s = 0.3\n",
    );
    let out = dir.join("run");
    let run = gaitlab()
        .args([
            "reproduce",
            "--robust-trials",
            "1",
            "--baseline-trials",
            "1",
            "--verify-trials",
            "2",
            "--preset",
        ])
        .arg(&asks)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_ran(&run);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("## Level 2: activities beyond walking forward"),
        "{report}"
    );
    assert!(
        report.contains("| `turn_left` | 90° (the feet within 10 cm) |")
            && report.contains("| `walk_backward` | 0.3 m |")
    );
    assert!(
        report.contains("## Level 3: the task goto") && report.contains("turn_left, walk_backward")
    );
    assert!(
        report.contains("for 1.2 s, after holding StandInit 0.3 s when it changes the activity"),
        "{report}"
    );
    // The right turn is the left one's mirror image, not learned.
    assert!(
        report.contains(
            "| `turn_right` | 90° (the feet within 10 cm) | the mirror image of `turn_left`'s:"
        ),
        "{report}"
    );
    let right: serde_json::Value = serde_json::from_slice(
        &std::fs::read(out.join("activities/turn_right/summary.json")).unwrap(),
    )
    .unwrap();
    let left: serde_json::Value = serde_json::from_slice(
        &std::fs::read(out.join("activities/turn_left/summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(
        right["mirror_of"].as_str().map(Path::new),
        Some(out.join("activities/turn_left").as_path())
    );
    assert_eq!(right["env_steps"], left["env_steps"]);
    assert!(
        !out.join("activities/turn_right/walker/metrics.jsonl")
            .exists()
    );
    for f in [
        "activities/turn_left/replay.html",
        "activities/walk_backward/summary.json",
        "goto/summary.json",
        "goto/replay.html",
        "report.html",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // Other spellings of the same --out resume it: every step is read back (where the
    // poses and the activities' folder were refused as differing).
    for spelling in ["./run", "run"] {
        let again = gaitlab()
            .args([
                "reproduce",
                "--robust-trials",
                "1",
                "--baseline-trials",
                "1",
                "--verify-trials",
                "2",
                "--preset",
            ])
            .arg(&asks)
            .args(["--out", spelling])
            .current_dir(&dir)
            .output()
            .unwrap();
        assert_ran(&again);
        assert_eq!(
            std::fs::read_to_string(out.join("report.md")).unwrap(),
            report,
            "{spelling}"
        );
    }
}

/// StandInit (1) and a squat (24: 55° more knee, the hips and ankles half each).
fn stand_and_squat(dir: &Path) -> PathBuf {
    let robot = nao();
    let mut t = robot.stand_init;
    for leg in robot.legs {
        t[leg.knee_pitch] += 55f64.to_radians();
        t[leg.hip_pitch] -= 27.5f64.to_radians();
        t[leg.ankle_pitch] -= 27.5f64.to_radians();
    }
    stand_and(dir, "squat.toml", 24, &t)
}

#[test]
fn standing_up_starts_crouched_and_is_measured_by_the_torso_height() {
    let dir = empty_dir("activity-stand");
    let base = activity_preset(&dir);
    let preset = extending(
        dir.join("stand.toml"),
        &base,
        "\n[activity.stand_up]\nstart_pose = 24\ngoal_hold_s = 1.0\nmax_episode_s = 3.0\n",
    );
    let out = dir.join("stand");
    let summary = learn_json(&out, &preset, &stand_and_squat(&dir), "stand_up", "30");
    assert_eq!(summary["activity"], "stand_up");
    assert_eq!(
        (summary["goal"].as_f64(), summary["goal_unit"].as_str()),
        (Some(0.26), Some("m"))
    );
    assert_eq!(summary["drift_limit_m"].as_f64(), Some(0.1));
    let trials: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("trials.json")).unwrap()).unwrap();
    assert_eq!(trials["config"]["activity"], "stand_up");
    assert_eq!(trials["config"]["stand_height_m"].as_f64(), Some(0.26));
    assert_eq!(trials["config"]["hold_s"].as_f64(), Some(1.0));
    for row in trials["rows"].as_array().unwrap() {
        let h = row["torso_height_m"].as_f64().unwrap();
        assert!(h > 0.15 && h < 0.30, "{row}");
    }
    let run = gaitlab()
        .args([
            "eval",
            &format!("activity:{}", out.display()),
            "--trials",
            "1",
        ])
        .args(["--seconds", "3", "--preset"])
        .arg(&preset)
        .output()
        .unwrap();
    assert_ran(&run);
    let printed = String::from_utf8_lossy(&run.stdout);
    assert!(
        printed.contains("stand_up: the torso at least 26.0 cm above the feet, held 1 s"),
        "{printed}"
    );

    // A walker file whose start pose its library lacks is refused by the field.
    let file = out.join("walker/walker_run.json");
    let mut walker: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    walker["task"]["start_pose"] = 99.into();
    std::fs::write(&file, walker.to_string()).unwrap();
    let run = gaitlab()
        .args([
            "eval",
            &format!("activity:{}", out.display()),
            "--trials",
            "1",
        ])
        .arg("--preset")
        .arg(&preset)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("walk.start_pose = 99") && err.contains("walker_run.json"),
        "{err}"
    );

    // A library without the start pose is refused by the field, before anything is
    // written.
    let absent = absent_dir("activity-stand-refused");
    let err = refused_learn("stand_up", &two_poses(&dir), &preset, &absent);
    assert!(
        err.contains("walk.start_pose = 24") && err.contains("it has 1, 2"),
        "{err}"
    );
}

/// Issue: a walker file edited to an action time of 1e9 s made `eval` hang; it is
/// held to the one action-time rule and refused, naming the field.
#[test]
fn a_walker_file_with_an_action_time_of_1e9_is_refused_not_run_for_ever() {
    let dir = empty_dir("activity-action-time-1e9");
    let preset = activity_preset(&dir);
    let lib = two_poses(&dir);
    let out = dir.join("turn");
    learn_json(&out, &preset, &lib, "turn_left", "60");
    let run_file = out.join("walker/walker_run.json");
    let mut run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&run_file).unwrap()).unwrap();
    run["task"]["action_time_s"] = serde_json::json!(1e9);
    std::fs::write(&run_file, serde_json::to_string(&run).unwrap()).unwrap();
    for gait in [
        format!("activity:{}", out.display()),
        format!("walker:{}", out.join("walker").display()),
    ] {
        let eval = gaitlab()
            .args(["eval", &gait, "--trials", "1", "--seconds", "1"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&eval.stderr);
        assert!(!eval.status.success(), "{gait} ran");
        assert!(
            err.contains("task.action_time_s = 1000000000") && err.contains("[0.02, 2] s"),
            "{gait}: {err}"
        );
    }
}
