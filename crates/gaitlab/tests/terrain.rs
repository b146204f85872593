//! Terrain and pushes end to end: the baseline walks metres down and up ramps with its
//! odometry intact and the fall rule measured from the ground, trials push on their
//! seed, and `robustness` runs its table and refuses bad input.

use gait_runs::baseline::BaselineGait;
use gait_runs::eval::{TrialConfig, evaluate};
use gait_runs::prelude::SimConfig;

use crate::common;
use common::{assert_ran, empty_dir, gaitlab, nao};

fn terrain(name: &str) -> gait_runs::prelude::Terrain {
    gait_runs::data::load_terrain(name).unwrap()
}

fn course(terrain_name: &str, push_n_s: f64, trials: usize) -> gait_runs::eval::EvalReport {
    let robot = nao();
    let mut gait = BaselineGait::preset("normal", &robot, 30.0).unwrap();
    let sim = SimConfig {
        terrain: terrain(terrain_name),
        wall_distance_m: 3.0,
        ..SimConfig::default()
    };
    let config = TrialConfig {
        trials,
        seconds: 30.0,
        goal_distance_m: 2.0,
        start_perturbation_deg: 2.0,
        push_n_s,
        ..TrialConfig::default()
    };
    evaluate(&mut gait, &robot, &sim, &config, &mut |_| {}).unwrap()
}

#[test]
fn the_baseline_walks_two_metres_down_and_up_ramps_and_its_odometry_holds() {
    for name in ["ramp-down-4", "ramp-up-4"] {
        let r = course(name, 0.0, 1);
        let t = &r.rows[0];
        assert!(!t.fell, "{name}: {t:?}");
        assert!(t.distance_m > 2.0, "{name}: {t:?}");
        let err = (t.odometry_distance_m - t.distance_m).abs() / t.distance_m;
        assert!(
            err < 0.05,
            "{name}: odometry {} m, truth {} m",
            t.odometry_distance_m,
            t.distance_m
        );
        assert_eq!(r.terrain.as_ref().unwrap().name, name);
    }
    // 2.5 m down 4°: the torso ends 15 cm below the start's floor, which an absolute
    // fall height would have called a fall. The run above stood; the ground under it:
    let ground = terrain("ramp-down-4");
    let drop = gait_runs::prelude::Ground::new(&ground).height_at(2.5, 0.0);
    assert!(drop < -0.15, "{drop}");
}

#[test]
fn a_trial_push_is_drawn_from_the_trial_seed_and_a_hard_one_topples() {
    let soft = course("flat", 1.0, 3);
    let again = course("flat", 1.0, 3);
    assert_eq!(soft.rows, again.rows, "one seed, one set of pushes");
    let pushes: Vec<_> = soft.rows.iter().map(|r| r.push.clone().unwrap()).collect();
    for p in &pushes {
        assert!((1.0..=29.0).contains(&p.at_s), "{p:?}");
        assert_eq!(p.impulse_n_s, 1.0);
    }
    assert!(
        pushes.windows(2).any(|w| w[0].at_s != w[1].at_s),
        "each trial draws its own time: {pushes:?}"
    );
    assert_eq!(
        soft.summary.falls, 0,
        "the baseline takes a 1 N·s shove: {:?}",
        soft.rows
    );
    let hard = course("flat", 12.0, 3);
    assert!(hard.summary.falls >= 2, "{:?}", hard.rows);
    assert!(course("flat", 0.0, 1).rows[0].push.is_none());
}

#[test]
fn robustness_runs_every_gait_on_every_condition() {
    let out = gaitlab()
        .args([
            "robustness",
            "baseline:normal",
            "baseline:fast",
            "--trials",
            "2",
        ])
        .args(["--seconds", "3", "--goal", "0.1", "--terrain", "flat"])
        .args(["--terrain", "bumps-1cm", "--push", "1", "--json"])
        .output()
        .unwrap();
    assert_ran(&out);
    let table: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let labels: Vec<&str> = table["conditions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["label"].as_str().unwrap())
        .collect();
    assert_eq!(labels, ["flat", "bumps-1cm", "push 1 N·s"]);
    let cells = table["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 6);
    for c in cells {
        assert_eq!(c["trials"], 2, "{c}");
        assert!(c["mean_speed_cm_s"].as_f64().unwrap() > 1.0, "{c}");
    }
    // The text table names each gait and condition.
    let text = gaitlab()
        .args([
            "robustness",
            "baseline:normal",
            "--trials",
            "1",
            "--seconds",
            "1",
        ])
        .args(["--terrain", "ramp-up-2", "--push", "0"])
        .output()
        .unwrap();
    assert_ran(&text);
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(
        text.contains("[1] baseline:normal") && text.contains("ramp-up-2"),
        "{text}"
    );
    assert!(
        !text.contains("push"),
        "--push 0 adds no push condition: {text}"
    );
}

#[test]
fn robustness_refuses_terrain_flat_twice_and_preset_nope_lists_every_shipped_preset() {
    let refused = |args: &[&str], says: &str| {
        let started = std::time::Instant::now();
        let run = gaitlab()
            .args(["robustness", "--trials", "1", "--seconds", "1"])
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(
            run.status.code() == Some(1) && err.contains(says),
            "{args:?}: {err}"
        );
        // Refused before any trial.
        assert!(started.elapsed().as_secs() < 20, "{args:?}");
        assert!(run.stdout.is_empty(), "{args:?}");
    };
    let twice = ": given twice; each";
    refused(
        &["baseline:normal", "--terrain", "flat", "--terrain", "flat"],
        &format!("terrain flat{twice} terrain is one row"),
    );
    refused(
        &["baseline:normal", "--push", "1", "--push", "1"],
        &format!("push 1 N·s{twice} push is one row"),
    );
    refused(
        &["baseline:normal", "baseline:normal", "--terrain", "flat"],
        &format!("gait baseline:normal{twice} gait is one column"),
    );
    refused(
        &["baseline:normal", "--preset", "nope"],
        "shipped presets: activities, command_walk, gait, joint_walk, paper, tuned",
    );
}

#[test]
fn bad_terrains_and_pushes_are_refused_by_name() {
    let moon = gaitlab()
        .args(["eval", "baseline:normal", "--terrain", "moon"])
        .output()
        .unwrap();
    assert_eq!(moon.status.code(), Some(1));
    let err = String::from_utf8_lossy(&moon.stderr);
    assert!(
        err.contains("--terrain moon") && err.contains("ramp-up-4"),
        "{err}"
    );
    let dir = empty_dir("bad-terrain");
    let file = dir.join("cliff.toml");
    std::fs::write(
        &file,
        "name = \"cliff\"\n[surface]\nkind = \"step\"\nheight_m = 0.5\nstart_m = 0.3\n",
    )
    .unwrap();
    let cliff = gaitlab()
        .args(["robustness", "baseline:normal", "--terrain"])
        .arg(&file)
        .output()
        .unwrap();
    assert_eq!(cliff.status.code(), Some(1));
    let err = String::from_utf8_lossy(&cliff.stderr);
    assert!(
        err.contains("cliff.toml") && err.contains("height_m = 0.5"),
        "{err}"
    );
    for bad in ["-1", "80"] {
        let push = gaitlab()
            .args(["eval", "baseline:normal", &format!("--push={bad}")])
            .output()
            .unwrap();
        assert_eq!(push.status.code(), Some(1));
        assert!(
            String::from_utf8_lossy(&push.stderr).contains("push"),
            "{bad}"
        );
    }
}

#[test]
fn eval_randomise_draws_each_trials_physics_from_its_seed_for_any_gait() {
    let robot = nao();
    let mut gait = BaselineGait::preset("normal", &robot, 30.0).unwrap();
    let sim = SimConfig {
        wall_distance_m: 3.0,
        ..SimConfig::default()
    };
    let physics = gait_runs::prelude::JointWalkRandomisation {
        stiffness_spread_pct: 10.0,
        friction_range: Some([0.3, 1.0]),
        link_mass_spread_pct: 10.0,
        timestep_choices_s: vec![0.001, 0.002],
        ..Default::default()
    };
    let config = |physics| TrialConfig {
        trials: 4,
        seconds: 1.0,
        physics,
        ..TrialConfig::default()
    };
    let mut run = |c: &TrialConfig| evaluate(&mut gait, &robot, &sim, c, &mut |_| {}).unwrap();
    let nominal = run(&config(None));
    let drawn = run(&config(Some(physics.clone())));
    assert_eq!(
        drawn.config.physics.as_ref(),
        Some(&physics),
        "the report says so"
    );
    // With no start perturbation the nominal trials are one trial; drawn physics
    // makes each its own, and the same seed draws the same again.
    let distance =
        |r: &gait_runs::eval::EvalReport| r.rows.iter().map(|t| t.distance_m).collect::<Vec<_>>();
    assert!(
        distance(&nominal).windows(2).all(|w| w[0] == w[1]),
        "{:?}",
        distance(&nominal)
    );
    assert!(
        distance(&drawn).windows(2).any(|w| w[0] != w[1]),
        "{:?}",
        distance(&drawn)
    );
    assert_eq!(distance(&drawn), distance(&run(&config(Some(physics)))));
    // From the command line: a preset that has the table, and one that has not.
    let out = gaitlab()
        .args([
            "eval",
            "baseline:normal",
            "--trials",
            "2",
            "--seconds",
            "0.5",
        ])
        .args(["--randomise", "joint_walk", "--json"])
        .output()
        .unwrap();
    assert_ran(&out);
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["config"]["physics"]["stiffness_spread_pct"], 10.0);
    let paper = gaitlab()
        .args(["eval", "baseline:normal", "--randomise", "paper"])
        .output()
        .unwrap();
    assert_eq!(paper.status.code(), Some(1));
    let err = String::from_utf8_lossy(&paper.stderr);
    assert!(
        err.contains("--randomise paper") && err.contains("[joint_walk]"),
        "{err}"
    );
}
