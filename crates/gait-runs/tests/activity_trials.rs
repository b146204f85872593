//! Trials measure the activity they are asked for, by ground truth: the same walk of
//! the ZMP engine (forward) read as each activity.

use std::path::Path;

use gait_robot::RobotModel;
use gait_runs::baseline::BaselineGait;
use gait_runs::eval::{Gait, TrialConfig, TrialResult, evaluate, pose_counts, summarise_activity};
use gait_runs::gaits::PoseSequence;
use gait_sim::SimConfig;
use gait_tasks::Activity;
use gait_tasks::activity::{
    HELLO, SIDE_LEFT, SIT_DOWN, STAND_UP, TURN_LEFT, TURN_RIGHT, WALK_BACKWARD, WALK_FORWARD,
};

fn nao() -> RobotModel {
    RobotModel::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml"))
        .unwrap()
}

/// The one trial of `config` (its `trials` is 1) of `gait`.
fn one_trial(gait: &mut dyn Gait, config: &TrialConfig) -> TrialResult {
    let report = evaluate(gait, &nao(), &SimConfig::default(), config, &mut |_| {}).unwrap();
    report.rows.into_iter().next().unwrap()
}

/// One 3 s trial of the engine's `normal` walk measured as `activity`.
fn trial(activity: Activity) -> TrialResult {
    trial_within(activity, None)
}

/// [`trial`], the feet kept within `off_course_limit_m` of the walk's line.
fn trial_within(activity: Activity, off_course_limit_m: Option<f64>) -> TrialResult {
    let robot = nao();
    let mut gait = BaselineGait::preset("normal", &robot, 3.0).unwrap();
    let config = TrialConfig {
        trials: 1,
        seconds: 3.0,
        goal_distance_m: 0.05,
        activity,
        off_course_limit_m,
        ..TrialConfig::default()
    };
    one_trial(&mut gait, &config)
}

#[test]
fn one_walk_forward_measured_as_each_activity() {
    let forward = trial(WALK_FORWARD);
    assert!(
        forward.distance_m > 0.1 && forward.time_to_goal_s.is_some(),
        "{forward:?}"
    );
    assert!(!forward.left_deviation_limit);

    // Backward, it went the other way and never reached its goal.
    let backward = trial(WALK_BACKWARD);
    assert_eq!(backward.distance_m, -forward.distance_m);
    assert_eq!(backward.time_to_goal_s, None);
    assert_eq!(backward.cost_of_transport, None);

    // To the left, the distance is the sideways one.
    let left = trial(SIDE_LEFT);
    assert_eq!(left.distance_m, forward.lateral_m);
    assert!(
        left.distance_m.abs() < 0.05 && left.time_to_goal_s.is_none(),
        "{left:?}"
    );

    // As a turn, the feet walked away from where they stood: past the 10 cm drift, the
    // turn has left its limit, and it turned only a little.
    let turn = trial(TURN_LEFT);
    assert!(turn.max_drift_m > 0.1, "{turn:?}");
    assert!(turn.left_deviation_limit && turn.time_to_goal_s.is_none());
    assert!(turn.turned_deg.abs() < 5.0 && turn.turned_deg == forward.turned_deg);
    // Every activity runs the same physics.
    assert_eq!(turn.work_j, forward.work_j);
}

#[test]
fn a_walk_that_strays_from_its_line_has_left_its_limit() {
    let run = trial_within;
    // Walking forward, the engine's feet stay near the line; read as a side step, its
    // forward walk is all off the line.
    let forward = run(WALK_FORWARD, None);
    let stray = forward.off_course_m.unwrap();
    assert!(
        stray < 0.03 && forward.time_to_goal_s.is_some(),
        "{forward:?}"
    );
    let left = run(SIDE_LEFT, None);
    assert!(left.off_course_m.unwrap() > 0.1, "{left:?}");
    // A limit the walk stays within changes nothing; one it passes fails it.
    let within = run(WALK_FORWARD, Some(0.1));
    assert_eq!(within.time_to_goal_s, forward.time_to_goal_s);
    assert!(!within.left_deviation_limit);
    let narrow = run(WALK_FORWARD, Some(stray / 2.0));
    assert!(narrow.left_deviation_limit, "{narrow:?}");
    assert_eq!(narrow.time_to_goal_s, None);
    // Turns have no line; odometry of a forward walk is within a few centimetres.
    assert_eq!(run(TURN_LEFT, None).off_course_m, None);
    assert!(forward.odometry_error_m.unwrap() < 0.05, "{forward:?}");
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
        activity: TURN_RIGHT,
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

#[test]
fn the_poses_commanded_are_counted_most_first() {
    let row = |poses: Vec<u8>| TrialResult {
        poses,
        ..trial_row()
    };
    let rows = [row(vec![24, 24]), row(vec![24, 14, 14]), row(vec![])];
    assert_eq!(pose_counts(&rows), [(24, 3), (14, 2)]);
    // Ties go by id; a gait that names no poses gives none.
    assert_eq!(pose_counts(&[row(vec![7, 3])]), [(3, 1), (7, 1)]);
    assert!(pose_counts(&rows[2..]).is_empty());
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
        off_course_m: None,
        odometry_error_m: None,
        torso_height_m: 0.0,
        strokes: 0,
        sonar_distance_m: None,
        odometry_distance_m: 0.0,
        work_j: 0.0,
        cost_of_transport: None,
        servo_stiffness_scale: 1.0,
        push: None,
        poses: Vec::new(),
        velocity: None,
    }
}

/// StandInit with `knee_deg` more knee, the hips and ankles taking half each (the
/// torso upright): a crouch for 55 (60, commanded at once, falls backward).
fn squat(robot: &RobotModel, knee_deg: f64) -> gait_robot::Joints<f64> {
    let mut t = robot.stand_init;
    for leg in robot.legs {
        t[leg.knee_pitch] += knee_deg.to_radians();
        t[leg.hip_pitch] -= (knee_deg / 2.0).to_radians();
        t[leg.ankle_pitch] -= (knee_deg / 2.0).to_radians();
    }
    t
}

/// A gait that holds `hold` from a start posture of its own (or StandInit).
struct Holds {
    inner: PoseSequence,
    from: Option<gait_robot::Joints<f64>>,
}

impl Gait for Holds {
    fn name(&self) -> String {
        self.inner.name()
    }
    fn control_dt_s(&self) -> f64 {
        self.inner.control_dt_s()
    }
    fn start(&mut self, world: &mut gait_sim::World) -> gait_runs::Result<()> {
        self.inner.start(world)
    }
    fn tick(
        &mut self,
        world: &mut gait_sim::World,
        sensors: &gait_sim::Sensors,
    ) -> gait_runs::Result<()> {
        self.inner.tick(world, sensors)
    }
    fn start_posture(&self) -> Option<gait_robot::Joints<f64>> {
        self.from
    }
}

fn posture_trial(
    activity: Activity,
    hold: gait_robot::Joints<f64>,
    from: Option<gait_robot::Joints<f64>>,
) -> TrialResult {
    let mut gait = Holds {
        inner: PoseSequence::new("holds".into(), vec![hold], 0.1),
        from,
    };
    let config = TrialConfig {
        trials: 1,
        seconds: 4.0,
        activity,
        stop_at_goal: true,
        ..TrialConfig::default()
    };
    one_trial(&mut gait, &config)
}

#[test]
fn a_posture_trial_measures_the_torso_height_held_and_can_start_crouched() {
    let robot = nao();
    let (stand, crouch) = (robot.stand_init, squat(&robot, 55.0));
    // Crouching sits down: under 0.21 m, held 1 s (the hold counts in the time).
    let sat = posture_trial(SIT_DOWN, crouch, None);
    let t = sat.time_to_goal_s.expect("it sits");
    assert!((1.0..2.5).contains(&t), "{sat:?}");
    assert!(sat.torso_height_m <= 0.21 && !sat.fell && !sat.left_deviation_limit);
    // Standing still does not.
    let stood = posture_trial(SIT_DOWN, stand, None);
    assert_eq!(stood.time_to_goal_s, None, "{stood:?}");
    assert!((stood.torso_height_m - 0.268).abs() < 0.005, "{stood:?}");
    // Standing up from StandInit is there at once, and holds 1 s.
    let up = posture_trial(STAND_UP, stand, None);
    assert!((up.time_to_goal_s.unwrap() - 1.0).abs() < 0.15, "{up:?}");
    // From the crouch, holding it does not stand up; StandInit does, later.
    let stays = posture_trial(STAND_UP, crouch, Some(crouch));
    assert_eq!(stays.time_to_goal_s, None, "{stays:?}");
    assert!(stays.torso_height_m < 0.21, "{stays:?}");
    let rises = posture_trial(STAND_UP, stand, Some(crouch));
    let t = rises.time_to_goal_s.expect("it stands up");
    assert!(
        t > up.time_to_goal_s.unwrap() && rises.torso_height_m >= 0.26,
        "{rises:?}"
    );
}

#[test]
fn a_hello_trial_counts_the_right_hands_strokes_by_ground_truth() {
    let robot = nao();
    let arm = |pitch: f64, roll: f64, elbow: f64| {
        let mut t = robot.stand_init;
        t[robot.joint("RShoulderPitch").unwrap()] = pitch.to_radians();
        t[robot.joint("RShoulderRoll").unwrap()] = roll.to_radians();
        t[robot.joint("RElbowRoll").unwrap()] = elbow.to_radians();
        t
    };
    let (out, inward) = (arm(-10.0, -75.69, 29.59), arm(10.0, -5.69, 79.59));
    let run = |poses: Vec<gait_robot::Joints<f64>>| {
        let mut gait = PoseSequence::new("waves".into(), poses, 0.4);
        let config = TrialConfig {
            trials: 1,
            seconds: 3.0,
            activity: HELLO,
            stop_at_goal: true,
            hold_s: 0.0,
            ..TrialConfig::default()
        };
        one_trial(&mut gait, &config)
    };
    // Out, in, out: three strokes at the third pose's end.
    let waved = run(vec![out, inward]);
    assert_eq!(waved.strokes, 3, "{waved:?}");
    assert!(
        (waved.time_to_goal_s.unwrap() - 1.2).abs() < 1e-9,
        "{waved:?}"
    );
    // Holding the hand out is one stroke, however long.
    let held = run(vec![out]);
    assert_eq!((held.strokes, held.time_to_goal_s), (1, None), "{held:?}");
}

/// A gait that holds StandInit and notes the simulated time of each reading it is
/// given: at its ticks, and between them.
struct Reads {
    dt_s: f64,
    ticks: Vec<f64>,
    between: Vec<f64>,
}

impl Gait for Reads {
    fn name(&self) -> String {
        "reads".into()
    }
    fn control_dt_s(&self) -> f64 {
        self.dt_s
    }
    fn start(&mut self, _world: &mut gait_sim::World) -> gait_runs::Result<()> {
        Ok(())
    }
    fn tick(
        &mut self,
        world: &mut gait_sim::World,
        _sensors: &gait_sim::Sensors,
    ) -> gait_runs::Result<()> {
        self.ticks.push(world.time());
        Ok(())
    }
    fn between_ticks(
        &mut self,
        world: &mut gait_sim::World,
        _sensors: &gait_sim::Sensors,
    ) -> gait_runs::Result<()> {
        self.between.push(world.time());
        Ok(())
    }
}

#[test]
fn a_gait_is_given_the_readings_between_its_ticks_every_20_ms_as_training_reads_them() {
    // 0.15 s ticks, as an activity's actions: readings 20, 40, ... 140 ms into each,
    // where a training episode's odometry reads them (`WalkEnv`), and none at a tick.
    let mut gait = Reads {
        dt_s: 0.15,
        ticks: Vec::new(),
        between: Vec::new(),
    };
    let config = TrialConfig {
        trials: 1,
        seconds: 0.6,
        ..TrialConfig::default()
    };
    one_trial(&mut gait, &config);
    assert_eq!(gait.ticks.len(), 4);
    assert_eq!(gait.between.len(), 4 * 7, "{:?}", gait.between);
    let start = gait.ticks[0];
    for (k, t) in gait.between.iter().enumerate() {
        let into = (t - start) - 0.15 * (k / 7) as f64;
        let expected = 0.02 * (k % 7 + 1) as f64;
        assert!(
            (into - expected).abs() < 1e-9,
            "reading {k} at {into} s into its tick"
        );
    }
}
