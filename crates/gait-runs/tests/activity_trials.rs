//! Trials measure the activity they are asked for, by ground truth: the same walk of
//! the ZMP engine (forward) read as each activity.

use std::path::Path;

use gait_robot::RobotModel;
use gait_runs::baseline::BaselineGait;
use gait_runs::eval::{TrialConfig, TrialResult, evaluate, summarise_activity};
use gait_sim::SimConfig;
use gait_tasks::Activity;

fn nao() -> RobotModel {
    RobotModel::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml"))
        .unwrap()
}

/// One 3 s trial of the engine's `normal` walk measured as `activity`.
fn trial(activity: Activity) -> TrialResult {
    let robot = nao();
    let mut gait = BaselineGait::preset("normal", &robot, 3.0).unwrap();
    let config = TrialConfig {
        trials: 1,
        seconds: 3.0,
        goal_distance_m: 0.05,
        activity,
        ..TrialConfig::default()
    };
    let report = evaluate(
        &mut gait,
        &robot,
        &SimConfig::default(),
        &config,
        &mut |_| {},
    )
    .unwrap();
    report.rows.into_iter().next().unwrap()
}

#[test]
fn one_walk_forward_measured_as_each_activity() {
    let forward = trial(Activity::WalkForward);
    assert!(
        forward.distance_m > 0.1 && forward.time_to_goal_s.is_some(),
        "{forward:?}"
    );
    assert!(!forward.left_deviation_limit);

    // Backward, it went the other way and never reached its goal.
    let backward = trial(Activity::WalkBackward);
    assert_eq!(backward.distance_m, -forward.distance_m);
    assert_eq!(backward.time_to_goal_s, None);
    assert_eq!(backward.cost_of_transport, None);

    // To the left, the distance is the sideways one.
    let left = trial(Activity::SideLeft);
    assert_eq!(left.distance_m, forward.lateral_m);
    assert!(
        left.distance_m.abs() < 0.05 && left.time_to_goal_s.is_none(),
        "{left:?}"
    );

    // As a turn, the feet walked away from where they stood: past the 10 cm drift, the
    // turn has left its limit, and it turned only a little.
    let turn = trial(Activity::TurnLeft);
    assert!(turn.max_drift_m > 0.1, "{turn:?}");
    assert!(turn.left_deviation_limit && turn.time_to_goal_s.is_none());
    assert!(turn.turned_deg.abs() < 5.0 && turn.turned_deg == forward.turned_deg);
    // Every activity runs the same physics.
    assert_eq!(turn.work_j, forward.work_j);
}

#[test]
fn a_turns_summary_gives_a_rate_and_no_walking_speed() {
    let row = |time: Option<f64>, turned: f64| TrialResult {
        time_to_goal_s: time,
        turned_deg: turned,
        max_drift_m: 0.04,
        ..trial_row()
    };
    let rows = [row(Some(3.0), 92.0), row(Some(5.0), 95.0), row(None, 40.0)];
    let config = TrialConfig {
        activity: Activity::TurnRight,
        goal_turn_deg: 80.0,
        ..TrialConfig::default()
    };
    let s = summarise_activity(&rows, &config);
    assert_eq!(s.reached_goal, 2);
    assert_eq!(s.turn_rate_deg_s, Some(20.0));
    assert_eq!(s.goal_speed_cm_s, None);
    assert!((s.mean_turned_deg - 227.0 / 3.0).abs() < 1e-12);
    assert_eq!(s.max_drift_m, 0.04);
    // A walk keeps its speed and has no rate.
    let walk = summarise_activity(&rows, &TrialConfig::default());
    assert_eq!(walk.turn_rate_deg_s, None);
    assert!((walk.goal_speed_cm_s.unwrap() - 2.0).abs() < 1e-12);
}

fn trial_row() -> TrialResult {
    TrialResult {
        trial: 0,
        seed: 0,
        time_to_goal_s: None,
        distance_m: 0.0,
        mean_speed_cm_s: 0.0,
        duration_s: 5.0,
        fell: false,
        fall_time_s: None,
        max_yaw_deg: 0.0,
        left_deviation_limit: false,
        turned_deg: 0.0,
        max_drift_m: 0.0,
        lateral_m: 0.0,
        sonar_distance_m: None,
        odometry_distance_m: 0.0,
        work_j: 0.0,
        cost_of_transport: None,
        servo_stiffness_scale: 1.0,
        push: None,
    }
}
