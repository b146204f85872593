//! `gaitlab walk continuous`: the walk by continuous control learned end to end
//! through the level runner, read back when finished, and its bad input refused
//! before anything is written.

use crate::common;
use common::{absent_dir, assert_ran, gaitlab};

#[test]
fn a_tiny_continuous_walk_is_learned_checked_and_read_back() {
    let dir = absent_dir("walk-continuous");
    let preset = dir.with_extension("toml");
    std::fs::copy(common::tiny_joint_walk_preset(), &preset).unwrap();
    let args = |json: bool| {
        let mut cmd = gaitlab();
        cmd.args(["walk", "continuous", "--preset"])
            .arg(&preset)
            .arg("--out")
            .arg(&*dir);
        if json {
            cmd.arg("--json");
        }
        cmd.output().unwrap()
    };
    let out = args(true);
    assert_ran(&out);
    let result: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(result["steps"].as_u64().unwrap() >= 2048, "{result}");
    // A nominal 2 s episode of a barely trained policy: it stood or fell, and
    // the check says which by ground truth.
    let last = &result["last"];
    assert!(last["seconds"].as_f64().unwrap() > 0.0, "{result}");
    assert!(dir.join("config.toml").exists());
    for file in [
        "policy.safetensors",
        "result.json",
        "ppo_metrics.jsonl",
        "config.toml",
    ] {
        assert!(
            dir.join("walker").join(file).exists(),
            "walker/{file} missing"
        );
    }
    let kept = gait_runs::prelude::BoxPolicy::load(&dir.join("walker/policy.safetensors")).unwrap();
    assert_eq!(
        kept.action_bounds().0.len(),
        11,
        "one action per NAO leg motor"
    );
    // Run again: read back, the same result.
    let again = args(true);
    assert_ran(&again);
    assert_eq!(again.stdout, out.stdout);
    // The walker is a gait: `eval walker:DIR` runs it closed loop on the
    // trial's own sensors.
    let eval = gaitlab()
        .args(["eval", &format!("walker:{}", dir.display())])
        .args(["--trials", "2", "--seconds", "2", "--json"])
        .output()
        .unwrap();
    assert_ran(&eval);
    let trials: serde_json::Value = serde_json::from_slice(&eval.stdout).unwrap();
    assert_eq!(trials["summary"]["trials"].as_u64(), Some(2), "{trials}");
    assert_eq!(trials["rows"].as_array().map(Vec::len), Some(2), "{trials}");
    // A walk straight on follows no command: the command walker's measures refuse it.
    for args in [
        vec![
            "walk".to_owned(),
            "commands".to_owned(),
            dir.display().to_string(),
        ],
        vec!["eval".to_owned(), format!("goto:{}", dir.display())],
    ] {
        let out = gaitlab().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("follows no command"), "{args:?}: {err}");
        assert!(!dir.join("commands.json").exists(), "nothing written");
    }
    // Its settings are read back as a preset is: a hand-edited bound is refused,
    // naming the file and the field.
    let file = dir.join("walker/joint_walker.json");
    let text = std::fs::read_to_string(&file).unwrap();
    let mut edited: serde_json::Value = serde_json::from_str(&text).unwrap();
    edited["action_scale_rad"] = serde_json::json!(5.0);
    std::fs::write(&file, edited.to_string()).unwrap();
    let out = gaitlab()
        .args(["eval", &format!("walker:{}", dir.display())])
        .args(["--trials", "1", "--seconds", "1"])
        .output()
        .unwrap();
    std::fs::write(&file, &text).unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("joint_walker.json") && err.contains("action_scale_rad"),
        "{err}"
    );
}

#[test]
fn a_preset_without_the_table_and_a_bad_budget_are_refused_before_writing() {
    let dir = absent_dir("walk-continuous-bad");
    let out = gaitlab()
        .args(["walk", "continuous", "--preset", "paper", "--out"])
        .arg(&*dir)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("preset paper has no [joint_walk] table"),
        "{err}"
    );
    assert!(!dir.exists(), "nothing written");

    let out = gaitlab()
        .args(["walk", "continuous", "--steps", "99999999999999", "--out"])
        .arg(&*dir)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("joint_walk.total_steps"), "{err}");
    assert!(!dir.exists(), "nothing written");
}

#[test]
fn reproduce_learns_a_presets_continuous_walk_tries_it_and_reports_it() {
    let out = absent_dir("reproduce-joint-walk");
    // The smoke reproduction with the tiny [joint_walk] table added, a command
    // walker's.
    let preset = out.with_extension("toml");
    let text = std::fs::read_to_string(common::smoke_preset()).unwrap()
        + "\n"
        + &std::fs::read_to_string(common::tiny_joint_walk_preset()).unwrap()
        + "\n[joint_walk.task.commands]\nhold_s = [0.5, 1.0]\n";
    std::fs::write(&preset, text).unwrap();
    let reproduce = || {
        gaitlab()
            .args([
                "reproduce",
                "--robust-trials",
                "2",
                "--baseline-trials",
                "1",
            ])
            .arg("--preset")
            .arg(&preset)
            .arg("--out")
            .arg(&*out)
            .output()
            .unwrap()
    };
    let run = reproduce();
    assert_ran(&run);
    let dir = out.join("joint_walk");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        summary["trials"]["trials"], 2,
        "the protocol's trials: {summary}"
    );
    assert_eq!(summary["protocol"]["seconds"], 30.0);
    assert_eq!(summary["protocol"]["goal_distance_m"], 2.0);
    assert!(summary["result"]["steps"].as_u64().unwrap() >= 2048);
    let curve = summary["curve"].as_array().unwrap();
    assert!(!curve.is_empty() && curve.len() <= 8, "{summary}");
    let trials: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("trials.json")).unwrap()).unwrap();
    assert_eq!(trials["rows"].as_array().map(Vec::len), Some(2));
    assert_eq!(trials["wall_distance_m"], 3.0, "the protocol's wall");
    // The command walker's moves, tracking and goto, two trials each.
    assert_eq!(
        summary["commands"]["moves"].as_array().map(Vec::len),
        Some(6)
    );
    assert_eq!(summary["commands"]["tracking"][0]["trials"], 2);
    assert_eq!(summary["goto"]["trials"], 2);
    for file in ["commands.json", "goto.json"] {
        assert!(dir.join(file).is_file(), "{file}");
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("## Level 2: the walk by continuous control (beyond the paper)")
            && report.contains("| steps | wall time (s) | episodes ended |")
            && report.contains("| walk_backward |")
            && report.contains("The `goto` task over it"),
        "{report}"
    );
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.contains("walk by continuous control: "), "{stdout}");
    // Run again: every step read back, the joint walk's too.
    let again = reproduce();
    assert_ran(&again);
    let stdout = String::from_utf8_lossy(&again.stdout);
    assert!(
        stdout.contains("falls, ") && stdout.contains("(read back); wrote"),
        "{stdout}"
    );
}

#[test]
fn a_command_walker_is_learned_and_eval_holds_the_command_asked() {
    let dir = absent_dir("command-walker");
    let preset = dir.with_extension("toml");
    let text = std::fs::read_to_string(common::tiny_joint_walk_preset()).unwrap()
        + "\n[joint_walk.task.commands]\nhold_s = [0.5, 1.0]\n";
    std::fs::write(&preset, text).unwrap();
    let learn = gaitlab()
        .args(["walk", "continuous", "--preset"])
        .arg(&preset)
        .arg("--out")
        .arg(&*dir)
        .output()
        .unwrap();
    assert_ran(&learn);
    let eval = |gait: &str, command: &str| {
        gaitlab()
            .args(["eval", gait, "--trials", "1", "--seconds", "1", "--json"])
            .arg(format!("--command={command}"))
            .output()
            .unwrap()
    };
    let walker = format!("walker:{}", dir.display());
    assert_ran(&eval(&walker, "0,0.05,-0.5"));
    for (gait, command, says) in [
        (walker.as_str(), "1,2", "give three numbers VX,VY,WZ"),
        (walker.as_str(), "0,0,5", "yaw_rate_rad_s"),
        ("baseline:normal", "0.1,0,0", "follows no command"),
    ] {
        let out = eval(gait, command);
        assert_eq!(
            out.status.code(),
            Some(if says.contains("three") { 2 } else { 1 }),
            "{command}"
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("--command") && err.contains(says),
            "{command}: {err}"
        );
    }
    // A move: the activity's command held, its trials stopped at its goal, the
    // velocity achieved measured.
    let turn = gaitlab()
        .args(["eval", &walker, "--trials", "1", "--seconds", "1", "--json"])
        .args(["--activity", "turn_left"])
        .output()
        .unwrap();
    assert_ran(&turn);
    let report: serde_json::Value = serde_json::from_slice(&turn.stdout).unwrap();
    assert_eq!(report["config"]["activity"], "turn_left");
    assert_eq!(report["config"]["stop_at_goal"], true);
    assert_eq!(report["config"]["goal_turn_deg"], 90.0);
    let velocity = &report["rows"][0]["velocity"];
    assert_eq!(velocity["command"], serde_json::json!([0.0, 0.0, 0.5]));
    for (gait, activity, says) in [
        ("baseline:normal", "turn_left", "no command walker"),
        (walker.as_str(), "sit_down", "walks and turns only"),
        (walker.as_str(), "dance", "not an activity"),
    ] {
        let out = gaitlab()
            .args(["eval", gait, "--activity", activity])
            .output()
            .unwrap();
        assert_ne!(out.status.code(), Some(0), "{gait} {activity}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "{gait} {activity}: {err}");
    }
    // The moves and the tracking table, written into the run directory.
    let measured = gaitlab()
        .args(["walk", "commands"])
        .arg(&*dir)
        .args(["--trials", "1", "--seconds", "1", "--still-seconds", "2"])
        .output()
        .unwrap();
    assert_ran(&measured);
    let stdout = String::from_utf8_lossy(&measured.stdout);
    assert!(
        stdout.contains("| turn_right |") && stdout.contains("Tracking"),
        "{stdout}"
    );
    let file = dir.join("commands.json");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    assert_eq!(report["moves"].as_array().unwrap().len(), 6);
    assert_eq!(report["tracking"].as_array().unwrap().len(), 15);
    assert_eq!(
        report["tracking"][0]["command"],
        serde_json::json!([0.0, 0.0, 0.0])
    );
    assert_eq!(report["still_seconds"], 2.0);
    // goto over it: the DQN task's markers, trial for trial.
    let goto = gaitlab()
        .arg("eval")
        .arg(format!("goto:{}", dir.display()))
        .args(["--trials", "2", "--json"])
        .output()
        .unwrap();
    assert_ran(&goto);
    let report: serde_json::Value = serde_json::from_slice(&goto.stdout).unwrap();
    let config = gait_runs::goto::GotoConfig::default();
    for k in 0..2 {
        let seed = gait_runs::prelude::derive_seed_indexed(0, "task-trial", k);
        let marker = gait_runs::goto::Marker::draw(&config, seed);
        let row = &report["rows"][k as usize];
        assert_eq!(row["seed"], seed);
        assert_eq!(row["marker_m"], serde_json::json!(marker.xy_m));
    }
    let out = gaitlab()
        .args(["eval", "goto:/nonexistent-walker", "--trials", "1"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a `walk continuous` run"));
    // The learned task over it: its actions the moves' commands, one policy
    // walking them all; evaluated as any task; a posture it cannot do refused.
    let task_preset = dir.with_extension("goto.toml");
    std::fs::write(
        &task_preset,
        "[goto]\nactivities = [\"walk_forward\", \"turn_left\", \"turn_right\"]\n\
         total_steps = 12\neval_every_steps = 6\ncheck_markers = 2\nmax_episode_s = 3.0\n",
    )
    .unwrap();
    let task = dir.with_extension("task");
    let learn = gaitlab()
        .args([
            "task",
            "learn",
            "goto",
            "--trials",
            "2",
            "--json",
            "--activities",
        ])
        .arg(&*dir)
        .arg("--preset")
        .arg(&task_preset)
        .arg("--out")
        .arg(&task)
        .output()
        .unwrap();
    assert_ran(&learn);
    let eval = gaitlab()
        .arg("eval")
        .arg(format!("task:{}", task.display()))
        .args(["--trials", "2", "--json"])
        .output()
        .unwrap();
    assert_ran(&eval);
    let report: serde_json::Value = serde_json::from_slice(&eval.stdout).unwrap();
    assert_eq!(report["rows"].as_array().unwrap().len(), 2);
    std::fs::write(
        &task_preset,
        "[goto]\nactivities = [\"walk_forward\", \"sit_down\"]\ntotal_steps = 12\n",
    )
    .unwrap();
    let refused = gaitlab()
        .args(["task", "learn", "goto", "--activities"])
        .arg(&*dir)
        .arg("--preset")
        .arg(&task_preset)
        .arg("--out")
        .arg(dir.with_extension("refused"))
        .output()
        .unwrap();
    assert_eq!(refused.status.code(), Some(1));
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        err.contains("sit_down") && err.contains("walks and turns only"),
        "{err}"
    );
    assert!(!dir.with_extension("refused").exists());
}

/// `mirror_coef` in the preset's `[joint_walk.ppo]`: the run learns with the mirror
/// loss (logged every iteration) and resumes under it; a negative one is refused
/// before anything is written.
#[test]
fn a_walk_learned_with_the_mirror_loss_logs_it() {
    let dir = absent_dir("walk-mirror");
    let preset = dir.with_extension("toml");
    let text = std::fs::read_to_string(common::tiny_joint_walk_preset()).unwrap();
    let mirrored = text.replace(
        "[joint_walk.ppo]\n",
        "[joint_walk.ppo]\nmirror_coef = 1.0\n",
    );
    assert_ne!(
        mirrored, text,
        "the tiny preset has a [joint_walk.ppo] table"
    );
    std::fs::write(&preset, &mirrored).unwrap();
    let learn = || {
        gaitlab()
            .args(["walk", "continuous", "--preset"])
            .arg(&preset)
            .arg("--out")
            .arg(&*dir)
            .output()
            .unwrap()
    };
    assert_ran(&learn());
    let metrics = std::fs::read_to_string(dir.join("walker/ppo_metrics.jsonl")).unwrap();
    assert!(metrics.lines().count() > 0);
    for line in metrics.lines() {
        let m: serde_json::Value = serde_json::from_str(line).unwrap();
        assert!(
            m["mirror_loss"].as_f64().is_some_and(f64::is_finite),
            "{line}"
        );
    }
    assert_ran(&learn());
    let bad = absent_dir("walk-mirror-bad");
    std::fs::write(
        &preset,
        text.replace(
            "[joint_walk.ppo]\n",
            "[joint_walk.ppo]\nmirror_coef = -1.0\n",
        ),
    )
    .unwrap();
    let out = gaitlab()
        .args(["walk", "continuous", "--preset"])
        .arg(&preset)
        .arg("--out")
        .arg(&*bad)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("mirror_coef") && err.contains("-1"), "{err}");
    assert!(!bad.exists(), "nothing written");
}

/// A command walker with the teacher as its feed-forward: the run keeps the grid
/// and the switch with the walker, `eval` adds the actions to the teacher's targets
/// of the command held (a barely learned policy walks as the engine does: ahead
/// under a forward command, nowhere under a still one), and the ONNX export refuses
/// a walker whose graph would lack them.
#[test]
fn a_feedforward_command_walker_walks_its_teachers_gait_under_eval() {
    let dir = absent_dir("feedforward-walker");
    let preset = dir.with_extension("toml");
    let text = std::fs::read_to_string(common::tiny_joint_walk_preset())
        .unwrap()
        .replace("episode_s = 2.0\n", "episode_s = 2.0\nfeedforward = true\n")
        + "\n[joint_walk.task.commands]\nhold_s = [0.5, 1.0]\n\
           \n[joint_walk.teacher]\nmode = \"fast\"\n\
           \n[joint_walk.teacher.command_grid]\nforward_m_s = [0.0, 0.15]\nleft_m_s = [0.0]\nturn_rad_s = [0.0]\n";
    std::fs::write(&preset, text).unwrap();
    let learn = gaitlab()
        .args(["walk", "continuous", "--preset"])
        .arg(&preset)
        .arg("--out")
        .arg(&*dir)
        .output()
        .unwrap();
    assert_ran(&learn);
    let saved: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("walker/joint_walker.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(saved["feedforward"], true);
    assert_eq!(
        saved["command_reference"]["cycles"]
            .as_array()
            .unwrap()
            .len(),
        2
    );
    let walker = format!("walker:{}", dir.display());
    let forward = |command: &str| {
        let out = gaitlab()
            .args(["eval", &walker, "--trials", "1", "--seconds", "4", "--json"])
            .arg(format!("--command={command}"))
            .output()
            .unwrap();
        assert_ran(&out);
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        report["rows"][0]["velocity"]["vx_m_s"].as_f64().unwrap()
    };
    let (ahead, still) = (forward("0.15,0,0"), forward("0,0,0"));
    assert!(ahead > 0.03 && still.abs() < 0.01, "{ahead} {still}");
    let out = gaitlab()
        .args(["export", &walker, "--out"])
        .arg(dir.join("w.onnx"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("feedforward"));
    assert!(!dir.join("w.onnx").exists());
}
