//! The evaluation harness and the ZMP baseline: trivial gaits, a short walk, the
//! `eval` and `baseline` commands end to end, and their errors.

use gait_runs::Result;
use gait_runs::baseline::BaselineGait;
use gait_runs::eval::{EvalReport, Gait, TrialConfig, evaluate};
use gait_runs::prelude::WalkSettings;
use gait_runs::prelude::{LibraryPose, PoseLibrary, PoseRegion, Side};
use gait_runs::prelude::{Sensors, SimConfig, World};

use crate::common;
use common::{assert_ran, empty_dir, gaitlab, nao};

/// Holds StandInit; optionally pushes the torso forward with a constant force.
struct Stand {
    push_n: f64,
}

impl Gait for Stand {
    fn name(&self) -> String {
        format!("stand (push {} N)", self.push_n)
    }
    fn control_dt_s(&self) -> f64 {
        0.01
    }
    fn start(&mut self, world: &mut World) -> Result<()> {
        let stand = world.robot().stand_init;
        world.set_targets_clamped(&stand);
        Ok(())
    }
    fn tick(&mut self, world: &mut World, _sensors: &Sensors) -> Result<()> {
        world.push_torso([self.push_n, 0.0, 0.0]);
        Ok(())
    }
}

fn run(gait: &mut dyn Gait, config: &TrialConfig) -> EvalReport {
    let mut seen = 0;
    let report = evaluate(gait, &nao(), &SimConfig::default(), config, &mut |_| {
        seen += 1
    })
    .unwrap();
    assert_eq!(seen, config.trials, "progress is called once per trial");
    report
}

#[test]
fn standing_still_covers_nothing_and_does_not_fall() {
    let config = TrialConfig {
        trials: 2,
        seconds: 1.0,
        start_perturbation_deg: 1.0,
        ..TrialConfig::default()
    };
    let r = run(&mut Stand { push_n: 0.0 }, &config);
    assert_eq!(r.rows.len(), 2);
    for t in &r.rows {
        assert!(t.distance_m.abs() < 0.005, "{t:?}");
        assert!(
            !t.fell && t.fall_time_s.is_none() && t.time_to_goal_s.is_none(),
            "{t:?}"
        );
        assert!(
            (t.duration_s - 1.0).abs() < 1e-9 && t.max_yaw_deg < 1.0,
            "{t:?}"
        );
    }
    assert_ne!(r.rows[0].seed, r.rows[1].seed, "trials get their own seeds");
    assert_eq!((r.summary.falls, r.summary.reached_goal), (0, 0));
    assert_eq!(r.summary.mean_time_to_goal_s, None);
}

#[test]
fn a_push_over_is_a_fall_and_ends_the_trial() {
    let config = TrialConfig {
        trials: 1,
        seconds: 4.0,
        ..TrialConfig::default()
    };
    let r = run(&mut Stand { push_n: 40.0 }, &config);
    let t = &r.rows[0];
    assert!(t.fell, "{t:?}");
    let at = t.fall_time_s.unwrap();
    assert!(at < 4.0 && (t.duration_s - at).abs() < 1e-9, "{t:?}");
    assert_eq!(r.summary.falls, 1);
}

#[test]
fn the_baseline_walks_a_short_distance_without_falling() {
    let robot = nao();
    for (mode, settings) in [
        ("normal", WalkSettings::normal()),
        ("fast", WalkSettings::fast()),
    ] {
        let mut gait = BaselineGait::new(mode, settings, &robot, 0.16).unwrap();
        let config = TrialConfig {
            trials: 1,
            seconds: 3.0,
            ..TrialConfig::default()
        };
        let r = run(&mut gait, &config);
        let t = &r.rows[0];
        eprintln!("{mode}: {t:?}");
        assert!(!t.fell && !t.left_deviation_limit, "{mode}: {t:?}");
        // The plan ends with both feet 0.16 m ahead; feet slip a little.
        assert!(t.distance_m > 0.12 && t.distance_m < 0.20, "{mode}: {t:?}");
        assert!(t.time_to_goal_s.is_some_and(|s| s < 3.0), "{mode}: {t:?}");
        // The sonars see the wall come closer by about the same distance.
        let sonar = t.sonar_distance_m.expect("the wall is in sonar range");
        assert!(
            (sonar - t.distance_m).abs() < 0.03,
            "{mode}: sonar {sonar} vs {}",
            t.distance_m
        );
    }
}

#[test]
fn the_same_seed_gives_the_same_trials() {
    let robot = nao();
    let config = TrialConfig {
        trials: 2,
        seconds: 1.5,
        start_perturbation_deg: 2.0,
        seed: 7,
        ..TrialConfig::default()
    };
    let mut reports = Vec::new();
    for _ in 0..2 {
        let mut gait = BaselineGait::preset("fast", &robot, config.seconds).unwrap();
        reports.push(run(&mut gait, &config));
    }
    assert_eq!(reports[0], reports[1]);
    assert_ne!(
        reports[0].rows[0].distance_m, reports[0].rows[1].distance_m,
        "perturbed trials differ"
    );
}

#[test]
fn baseline_json_end_to_end() {
    let out = empty_dir("baseline");
    let o = gaitlab()
        .args([
            "baseline",
            "--trials",
            "2",
            "--seconds",
            "2",
            "--json",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_ran(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let file: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(v, file, "stdout and summary.json agree");
    let modes = v.as_array().expect("a list of modes");
    assert_eq!(modes.len(), 2);
    let by_mode = |mode: &str| {
        modes
            .iter()
            .find(|m| m["mode"] == mode)
            .expect(mode)
            .clone()
    };
    for mode in ["normal", "fast"] {
        let m = &by_mode(mode);
        for key in [
            "time_to_goal_s",
            "goal_distance_m",
            "speed_cm_s",
            "falls",
            "trials",
        ] {
            assert!(m.get(key).is_some(), "{mode}: no {key} in {m}");
        }
        assert_eq!(m["trials"], 2);
        assert!(m["speed_cm_s"].as_f64().unwrap() > 0.0, "{m}");
    }
    let speed = |m: &str| by_mode(m)["speed_cm_s"].as_f64().unwrap();
    assert!(speed("fast") > speed("normal"), "{v}");
    assert!(out.join("trials.json").exists() && out.join("config.json").exists());
    std::fs::remove_dir_all(out).unwrap();
}

#[test]
fn eval_json_end_to_end_for_the_baseline_and_a_pose_sequence() {
    let o = gaitlab()
        .args([
            "eval",
            "baseline:normal",
            "--trials",
            "2",
            "--seconds",
            "1.5",
            "--json",
        ])
        .output()
        .unwrap();
    assert_ran(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["gait"], "baseline:normal");
    assert_eq!(v["rows"].as_array().unwrap().len(), 2);
    for key in [
        "time_to_goal_s",
        "distance_m",
        "mean_speed_cm_s",
        "fell",
        "max_yaw_deg",
        "left_deviation_limit",
        "sonar_distance_m",
        "odometry_distance_m",
        "work_j",
        "cost_of_transport",
    ] {
        assert!(
            v["rows"][0].get(key).is_some(),
            "no {key} in {}",
            v["rows"][0]
        );
    }
    assert!(
        v["summary"]["mean_distance_m"].as_f64().unwrap() > 0.05,
        "{}",
        v["summary"]
    );
    // The robot's own odometry follows the walk, and walking costs positive work.
    for row in v["rows"].as_array().unwrap() {
        let (odo, truth) = (
            row["odometry_distance_m"].as_f64().unwrap(),
            row["distance_m"].as_f64().unwrap(),
        );
        assert!(
            (odo - truth).abs() < 0.02,
            "odometry {odo} m, walked {truth} m"
        );
        assert!(row["work_j"].as_f64().unwrap() > 0.0, "{row}");
    }
    let cot = v["summary"]["cost_of_transport"].as_f64().unwrap();
    assert!(cot > 0.1 && cot < 20.0, "cost of transport {cot}");

    // Two StandInit poses, alternated: a gait that goes nowhere.
    let robot = nao();
    let pose = |id| LibraryPose {
        id,
        foot: Side::Right,
        region: PoseRegion {
            x_cm: [-0.25, 0.25],
            y_cm: [-0.25, 0.25],
        },
        step: None,
        torso_cm: None,
        hand: None,
        found: true,
        iterations: 0,
        zmp_cm: None,
        joint_deg: LibraryPose::joint_deg_from(&robot, &robot.stand_init),
    };
    let dir = empty_dir("poses");
    let file = dir.join("poses.toml");
    PoseLibrary {
        robot: robot.name.clone(),
        preset: "test".into(),
        pose: vec![pose(1), pose(3)],
        mirrored: false,
    }
    .save(&file)
    .unwrap();
    let gait = format!("poses:{}:1,3,1", file.display());
    let o = gaitlab()
        .args(["eval", &gait, "--trials", "1", "--seconds", "1", "--json"])
        .output()
        .unwrap();
    assert_ran(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["rows"][0]["fell"], false);
    assert!(v["rows"][0]["distance_m"].as_f64().unwrap().abs() < 0.01);
    let o = gaitlab()
        .args(["eval", &format!("poses:{}:1,2", file.display())])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("pose 2 is not in"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // An action time that is not a whole number of 2 ms physics steps.
    let o = gaitlab()
        .args(["eval", &gait, "--action-time", "0.101"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("--action-time"),
        "{err}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn eval_off_course_holds_a_walk_to_its_line() {
    let eval = |extra: &[&str]| {
        let o = gaitlab()
            .args(["eval", "baseline:normal", "--trials", "1", "--seconds", "3"])
            .args(["--goal", "0.05", "--json"])
            .args(extra)
            .output()
            .unwrap();
        assert_ran(&o);
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["rows"][0].clone()
    };
    // Without a line the engine's walk covers 5 cm; held within 0.1 mm of its line
    // (its feet sway more than that), it does not, and its row says how far it strayed.
    let free = eval(&[]);
    assert!(free["time_to_goal_s"].as_f64().is_some(), "{free}");
    let held = eval(&["--off-course", "0.0001"]);
    let strayed = held["off_course_m"].as_f64().unwrap();
    assert!(strayed > 0.0001, "{held}");
    assert_eq!(held["time_to_goal_s"], serde_json::Value::Null, "{held}");
    // A line it keeps to changes nothing.
    let wide = eval(&["--off-course", "1.0"]);
    assert_eq!(wide["time_to_goal_s"], free["time_to_goal_s"]);
    // An impossible line is refused by its flag before anything runs.
    let o = gaitlab()
        .args(["eval", "baseline:normal", "--off-course=-1"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--off-course"));
}

#[test]
fn bad_gaits_and_impossible_trials_are_clear_errors() {
    for (gait, says) in [
        ("baseline", "expected one of"),
        ("baseline:slow", "normal, fast"),
        ("walk:normal", "unknown kind"),
        ("walker:/nonexistent/at-0.15", "/nonexistent/at-0.15"),
        ("walker:", "walker:DIR"),
        ("poses:lib.toml", "poses:FILE:ID"),
        ("poses:lib.toml:1,x", "not a number"),
        ("poses:/nonexistent/poses.toml:1", "/nonexistent/poses.toml"),
        ("baseline:/nonexistent/walk.toml", "/nonexistent/walk.toml"),
    ] {
        let o = gaitlab()
            .args(["eval", gait, "--trials", "1", "--seconds", "0.5"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{gait} was accepted");
        assert!(err.contains(says), "{gait}: {err}");
    }
    for cmd in ["eval", "baseline"] {
        for (flag, value) in [
            ("--seconds", "0"),
            ("--seconds", "-1"),
            ("--seconds", "nan"),
            ("--trials", "0"),
        ] {
            let mut c = gaitlab();
            c.arg(cmd);
            if cmd == "eval" {
                c.arg("baseline:normal");
            }
            let o = c.arg(format!("{flag}={value}")).output().unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(!o.status.success(), "{cmd} {flag} {value} was accepted");
            assert!(err.contains(flag), "{cmd} {flag} {value}: {err}");
        }
    }
}

/// The long check: 10 trials of 1 m for each mode (no fall, no deviation), and the
/// speeds of both modes over 8 cm in 10 trials of 5 s against the targets
/// (`normal` at least NAOqi's 3.92 cm/s, `fast` at least 6.153 cm/s and faster).
#[test]
#[ignore = "long: 30 trials of 5 to 15 s (about 10 s in the debug profile); run with --ignored"]
fn normal_walks_one_metre_ten_times_and_fast_is_faster() {
    let robot = nao();
    let sim = SimConfig {
        wall_distance_m: 3.0,
        ..SimConfig::default()
    };
    let metre = TrialConfig {
        trials: 10,
        seconds: 15.0,
        goal_distance_m: 1.0,
        start_perturbation_deg: 2.0,
        ..TrialConfig::default()
    };
    for mode in ["normal", "fast"] {
        let mut gait = BaselineGait::preset(mode, &robot, metre.seconds).unwrap();
        let r = evaluate(&mut gait, &robot, &sim, &metre, &mut |_| {}).unwrap();
        eprintln!("{mode}, 1 m: {:?}", r.summary);
        assert_eq!(
            (
                r.summary.reached_goal,
                r.summary.falls,
                r.summary.deviations
            ),
            (10, 0, 0),
            "{mode}: {:?}",
            r.summary
        );
    }
    let table = TrialConfig {
        start_perturbation_deg: 2.0,
        ..TrialConfig::default()
    };
    let mut speed = Vec::new();
    for mode in ["normal", "fast"] {
        let mut gait = BaselineGait::preset(mode, &robot, table.seconds).unwrap();
        let r = evaluate(
            &mut gait,
            &robot,
            &SimConfig {
                wall_distance_m: 0.8,
                ..SimConfig::default()
            },
            &table,
            &mut |_| {},
        )
        .unwrap();
        eprintln!("{mode}, 10 x 5 s: {:?}", r.summary);
        assert_eq!(
            (r.summary.reached_goal, r.summary.falls),
            (10, 0),
            "{mode}: {:?}",
            r.summary
        );
        speed.push(r.summary.goal_speed_cm_s.unwrap());
    }
    assert!(
        speed[0] >= 3.92 && speed[1] >= 6.153 && speed[1] > speed[0],
        "{speed:?} cm/s"
    );
}

#[test]
fn eval_draws_each_trials_servo_stiffness_when_asked() {
    let run = |pct: &str| {
        let o = gaitlab()
            .args(["eval", "baseline:normal", "--trials", "3", "--seconds", "1"])
            .args(["--perturb-deg", "0", "--stiffness-pct", pct, "--json"])
            .output()
            .unwrap();
        assert_ran(&o);
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let scales = |v: &serde_json::Value| -> Vec<f64> {
        v["rows"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["servo_stiffness_scale"].as_f64().unwrap())
            .collect()
    };
    let (spread, plain) = (run("10"), run("0"));
    let s = scales(&spread);
    assert!(s.iter().all(|k| (0.9..=1.1).contains(k)), "{s:?}");
    assert!(s[0] != s[1] && s[1] != s[2], "{s:?}");
    assert_eq!(scales(&plain), vec![1.0; 3]);
    // Without noise or a perturbation the plain trials repeat; the drawn servos differ.
    let d = |v: &serde_json::Value, k: usize| v["rows"][k]["distance_m"].as_f64().unwrap();
    assert_eq!(d(&plain, 0), d(&plain, 1));
    assert!(d(&spread, 0) != d(&spread, 1));
    let bad = gaitlab()
        .args(["eval", "baseline:normal", "--stiffness-pct", "80"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("stiffness_spread_pct = 80"));
}
