//! The pose environment against the contract, and its rewards.

use std::path::Path;

use gait_env::{Env, check_env};
use gait_robot::RobotModel;
use gait_sim::{SimConfig, World};
use gait_tasks::{FallDetection, PoseEnv, PoseRegion, PoseTarget, PoseTaskConfig, Side};

fn env(target: u8, config: PoseTaskConfig) -> PoseEnv {
    env_for(PoseTarget::paper(target).unwrap(), config)
}

fn env_for(target: PoseTarget, config: PoseTaskConfig) -> PoseEnv {
    env_on("nao", target, config).unwrap()
}

/// The pose task of `target` on a world of the shipped robot `name`.
fn env_on(
    name: &str,
    target: PoseTarget,
    config: PoseTaskConfig,
) -> Result<PoseEnv, gait_tasks::TaskError> {
    let toml =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../robots/{name}/{name}.toml"));
    let robot = RobotModel::load(toml).unwrap();
    let world = World::new(&robot, SimConfig::default()).unwrap();
    PoseEnv::new(world, target, config, FallDetection::GroundTruth)
}

#[test]
fn pose_env_passes_check_env() {
    let mut e = env(
        3,
        PoseTaskConfig {
            max_episode_steps: 40,
            ..PoseTaskConfig::default()
        },
    );
    assert_eq!(e.action_space().n(), 20);
    assert_eq!(e.observation_space().dim(), 4);
    let report = check_env(&mut e, 11, 60).unwrap();
    println!("{report:?}");
}

#[test]
fn stand_init_is_inside_no_region_but_pose_1_is_near() {
    let mut e = env(1, PoseTaskConfig::default());
    let obs = e.reset(Some(0)).unwrap();
    // The right foot's ZMP at StandInit, cm: near the centre of the sole.
    assert!(obs[2].abs() < 1.0 && obs[3].abs() < 1.0, "{obs:?}");
}

#[test]
fn leaning_forward_with_the_ankles_reaches_a_front_region_and_pays_the_goal() {
    // A user region on the right sole that a symmetric forward lean reaches (the
    // symmetric stance puts the right foot's ZMP about 0.3 cm inward, x < 0).
    let region = PoseRegion {
        x_cm: [-1.5, 0.5],
        y_cm: [2.0, 4.0],
    };
    let target = PoseTarget {
        id: 1,
        foot: Side::Right,
        region,
        step: None,
        torso_cm: None,
        hand: None,
    };
    // Scripted: decrease both AnklePitch (actions 9 and 19: joints 5 and 10 of
    // Table 1, "decrease") in turn until the episode ends.
    let mut e = env_for(target, PoseTaskConfig::default());
    e.reset(Some(0)).unwrap();
    let mut got = None;
    for k in 0..30 {
        let a = if k % 2 == 0 { 9 } else { 19 };
        let s = e.step(a).unwrap();
        if s.done() {
            got = Some(s);
            break;
        }
    }
    let s = got.expect("the episode ended");
    assert!(s.terminated && !s.truncated);
    assert_eq!(s.reward.term("goal"), Some(10.0));
    assert_eq!(s.reward.total(), 10.0);
    assert!(s.info.in_region);
    let [x, y] = s.info.zmp_cm[1].unwrap();
    assert!(region.contains([x, y]));
}

#[test]
fn leaning_too_far_forward_is_a_fall_with_the_fall_reward() {
    // Lean forward with ankles and hips beyond the paper's limits: widen Table 1's
    // LAnklePitch limits (an extra joint that names one of Table 1's gives it new
    // limits, no new module) so that the robot can topple.
    let config = PoseTaskConfig {
        extra_joints: vec![gait_tasks::ExtraJoint {
            joint: "LAnklePitch".into(),
            min_deg: -68.0,
            max_deg: 0.0,
            step_deg: None,
        }],
        step_deg: 5.0,
        ..PoseTaskConfig::default()
    };
    let mut e = env_for(PoseTarget::paper(4).unwrap(), config);
    assert_eq!(e.action_space().n(), 20);
    e.reset(Some(0)).unwrap();
    // Actions 8/9 are LAnklePitch's modules (the fifth joint of Table 1), 9 past -45°.
    let mut last = None;
    for k in 0..60 {
        let a = [9, 7, 17][k % 3];
        if !e.action_mask().is_allowed(a) {
            continue;
        }
        let s = e.step(a).unwrap();
        if s.done() {
            last = Some(s);
            break;
        }
    }
    let s = last.expect("the episode ended");
    if s.reward.term("fall") == Some(-10.0) {
        assert!(s.terminated);
        assert_eq!(s.reward.total(), -10.0);
    } else {
        panic!("expected a fall, got {:?}", s.reward);
    }
}

#[test]
fn a_config_with_an_impossible_module_time_is_refused() {
    let config = PoseTaskConfig {
        module_time_s: 0.1003,
        ..PoseTaskConfig::default()
    };
    let err = env_on("nao", PoseTarget::paper(1).unwrap(), config)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("module_time_s") && err.contains("0.1003"),
        "{err}"
    );
}

#[test]
fn tuned_options_add_the_lean_modules_the_targets_and_a_progress_term() {
    let config = PoseTaskConfig {
        lean_max_deg: Some(10.0),
        observe_targets: true,
        progress_per_cm: 1.0,
        ..PoseTaskConfig::default()
    };
    let mut e = env(2, config);
    assert_eq!(e.action_space().n(), 22);
    // 4 ZMP values and 11 scaled targets (10 Table 1 joints, the lean's lead joint).
    assert_eq!(e.observation_space().dim(), 15);
    let obs = e.reset(Some(0)).unwrap();
    assert_eq!(obs.len(), 15);
    assert!(obs[4..].iter().all(|v| (-1.0..=1.0).contains(v)));
    // Leaning forward with both ankles brings the right ZMP toward pose 2's region
    // (y 1.25-1.75 cm); the progress terms add up to the distance gained, in cm.
    let region = PoseTarget::paper(2).unwrap().region;
    let distance = |o: &[f32]| {
        let (x, y) = (o[2] as f64, o[3] as f64);
        let dx = (region.x_cm[0] - x).max(0.0).max(x - region.x_cm[1]);
        let dy = (region.y_cm[0] - y).max(0.0).max(y - region.y_cm[1]);
        dx.hypot(dy)
    };
    let mut total = 0.0;
    let mut last = obs.clone();
    for a in [9, 19, 9, 19] {
        let s = e.step(a).unwrap();
        total += f64::from(s.reward.term("progress").unwrap());
        let done = s.done();
        last = s.observation;
        if done {
            break;
        }
    }
    let gained = distance(&obs) - distance(&last);
    assert!(gained > 0.0, "{obs:?} -> {last:?}");
    assert!(
        (total - gained).abs() < 1e-4,
        "progress {total} vs gained {gained}"
    );
    check_env(&mut e, 5, 30).unwrap();
}

#[test]
fn the_lean_synergy_moves_the_centre_of_pressure_sideways_over_flat_feet() {
    let config = PoseTaskConfig {
        lean_max_deg: Some(10.0),
        ..PoseTaskConfig::default()
    };
    let mut e = env(6, config);
    let start = e.reset(Some(0)).unwrap();
    // Action 20 = Lean+1 deg (toward the left), five times.
    let mut obs = start.clone();
    for _ in 0..5 {
        obs = e.step(20).unwrap().observation;
    }
    // The load moves to the left foot: the right foot's ZMP x moves toward its left
    // (inner) edge, the left foot's too (x is right-positive on both feet).
    assert!(
        obs[2] < start[2] - 0.2 && obs[0] < start[0] - 0.2,
        "{start:?} -> {obs:?}"
    );
}

/// The `gait` preset's stepping-pose settings: the lean to 21°, wider leg limits, 2°.
fn stepping_config() -> PoseTaskConfig {
    let widen = |joint: &str, min_deg, max_deg| gait_tasks::ExtraJoint {
        joint: joint.into(),
        min_deg,
        max_deg,
        step_deg: None,
    };
    PoseTaskConfig {
        step_deg: 2.0,
        lean_max_deg: Some(21.0),
        max_episode_steps: 150,
        extra_joints: vec![
            widen("RHipPitch", -55.0, 0.0),
            widen("RKneePitch", 20.0, 90.0),
            widen("RAnklePitch", -60.0, 0.0),
        ],
        ..PoseTaskConfig::default()
    }
}

#[test]
fn a_stepping_pose_observes_both_loads_and_the_swing_foot() {
    let mut e = env_for(PoseTarget::stepping(17).unwrap(), stepping_config());
    assert_eq!(e.observation_space().dim(), 8);
    assert_eq!(e.action_space().n(), 22);
    let obs = e.reset(Some(0)).unwrap();
    // StandInit: the weight split about evenly, the feet side by side on the floor.
    assert!(
        (obs[4] - 0.5).abs() < 0.1 && (obs[5] - 0.5).abs() < 0.1,
        "{obs:?}"
    );
    assert!(obs[6].abs() < 0.2 && obs[7].abs() < 0.2, "{obs:?}");
    check_env(&mut e, 3, 40).unwrap();
}

#[test]
fn leaning_over_the_left_foot_and_lifting_the_right_pays_one_foot() {
    // Pose 17: stand on the left foot. Lean the pelvis over it (action 20: Lean +2°)
    // to 20°, then bend the right leg with its sole level (16: RKneePitch +22°, 15:
    // RHipPitch -10°, 19: RAnklePitch -12°): the right foot leaves the floor.
    let mut e = env_for(PoseTarget::stepping(17).unwrap(), stepping_config());
    e.reset(Some(0)).unwrap();
    let script = [[20; 10].as_slice(), &[16; 11], &[15; 5], &[19; 6]].concat();
    let mut last = None;
    for a in script {
        let s = e.step(a).unwrap();
        if s.done() {
            last = Some(s);
            break;
        }
    }
    let s = last.expect("the episode ended on the goal");
    assert!(
        s.terminated && s.reward.term("goal") == Some(10.0),
        "{:?} {:?}",
        s.reward,
        s.info
    );
    let r = s.info.reading;
    assert!(
        r.load[1] < 0.05 && r.swing_lift_cm(Side::Left) >= 1.0,
        "{r:?}"
    );
    // The same posture is no stride: pose 20 asks for both feet down, the right ahead.
    assert!(!PoseTarget::stepping(20).unwrap().met_by(&r, 0.0));
}

#[test]
fn the_hip_yaw_turns_the_feet_apart_as_the_robot_reads_them() {
    let toml = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml");
    let robot = RobotModel::load(toml).unwrap();
    let mut world = World::new(&robot, SimConfig::default()).unwrap();
    let read = |world: &mut World| {
        let s = world.sense();
        gait_tasks::PoseReading::sense(world, &s)
    };
    let standing = read(&mut world);
    assert!(
        standing.swing_turn_deg(Side::Right).abs() < 0.5,
        "{standing:?}"
    );
    // The NAO's HipYawPitch (both hips, one motor) at -20°, held 1 s: the toes turn
    // out (at +20° they turn in, as much the other way).
    let mut t = robot.stand_init;
    t[robot.legs[0].hip_yaw] -= 20f64.to_radians();
    world.set_targets_clamped(&t);
    world.step_n(500).unwrap();
    let open = read(&mut world);
    let turned = open.swing_turn_deg(Side::Right);
    // The feet turn apart (the left toe out to the left, the right one to the right)
    // by more than the 15° of the turning poses.
    assert!(turned > 15.0 && turned < 60.0, "{turned} {open:?}");
    assert!((open.swing_turn_deg(Side::Left) + turned).abs() < 1e-9);
    // A turning pose reads it: 23 asks for the feet turned 15-30° apart, both down.
    let both_down = PoseTarget::turning(23).unwrap();
    let step = both_down.step.unwrap();
    assert!(open.load[0] > 0.25 && open.load[1] > 0.25, "{open:?}");
    assert!(turned >= step.swing_turn_deg.unwrap()[0]);
}

#[test]
fn the_hip_rolls_spread_the_feet_as_the_robot_reads_them() {
    // At StandInit the feet stand 10 cm apart (the hips' 5 cm offsets), and a side
    // pose's observation ends with it.
    let mut e = env_for(PoseTarget::side(30).unwrap(), PoseTaskConfig::default());
    let obs = e.reset(Some(0)).unwrap();
    let apart = obs[obs.len() - 1];
    assert!((apart - 10.0).abs() < 0.3, "{obs:?}");
    // Each HipRoll 6° outward, each AnkleRoll 6° back so the soles stay flat, held
    // 1 s: both feet down some 15 cm apart, pose 30 (the feet apart, both down).
    let robot = e.world().robot().clone();
    let mut t = robot.stand_init;
    let [left, right] = &robot.legs;
    for (leg, out) in [(left, 1.0), (right, -1.0)] {
        t[leg.hip_roll] += out * 6f64.to_radians();
        t[leg.ankle_roll] -= out * 6f64.to_radians();
    }
    let world = e.world_mut();
    world.set_targets_clamped(&t);
    world.step_n(500).unwrap();
    let s = world.sense();
    let wide = gait_tasks::PoseReading::sense(world, &s);
    let apart = wide.feet_apart_cm();
    assert!(apart > 13.0 && apart < 18.0, "{apart} {wide:?}");
    assert!(wide.load[0] > 0.25 && wide.load[1] > 0.25, "{wide:?}");
    let step = PoseTarget::side(30).unwrap().step.unwrap();
    assert!(
        step.swing_out_cm
            .is_some_and(|[lo, hi]| apart >= lo && apart <= hi)
    );
    // Each sole carries its half on its inner edge (the legs stand splayed): the
    // right foot's ZMP 2.4 cm toward the left, inside pose 30's region.
    let zmp = wide.zmp_cm[Side::Right.index()].unwrap();
    assert!(zmp[0] > 2.0 && zmp[0] < 3.5, "{zmp:?}");
    assert!(PoseTarget::side(30).unwrap().met_by(&wide, 0.0), "{wide:?}");
}

#[test]
fn a_hello_pose_reads_the_hand_and_needs_a_robot_with_hands() {
    // At StandInit the right hand hangs 9.8 cm below the torso origin, 15 cm out:
    // raised it is not; the observation ends with its height and reach.
    let mut e = env_for(PoseTarget::hello(26).unwrap(), PoseTaskConfig::default());
    let obs = e.reset(Some(0)).unwrap();
    let [up, out] = [obs[obs.len() - 2], obs[obs.len() - 1]];
    assert!(
        (up + 9.8).abs() < 0.3 && (out - 15.0).abs() < 0.3,
        "{obs:?}"
    );
    let op3 =
        RobotModel::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/op3/op3.toml"))
            .unwrap();
    assert!(op3.hand_bodies.is_none());
    let err = env_on(
        "op3",
        PoseTarget::hello(25).unwrap(),
        PoseTaskConfig::default(),
    )
    .err()
    .unwrap()
    .to_string();
    assert!(
        err.contains("pose = 25") && err.contains("hand_bodies"),
        "{err}"
    );
}

#[test]
fn a_pose_task_can_begin_from_another_posture_restored_exactly() {
    // Pose 23 (the feet turned apart, both down) begun from StandInit with the hip
    // yaw at -20°: every episode starts with the feet already some 28° apart, the
    // same state each time, where one from StandInit starts with them parallel.
    let target = PoseTarget::turning(23).unwrap();
    let mut from_stand = env_for(target, PoseTaskConfig::default());
    let parallel = from_stand.reset(Some(0)).unwrap();
    let mut e = env_for(target, PoseTaskConfig::default());
    let robot = e.world().robot().clone();
    let mut open = robot.stand_init;
    open[robot.legs[0].hip_yaw] -= 20f64.to_radians();
    e.start_from(13, &open).unwrap();
    let first = e.reset(Some(0)).unwrap();
    let turned = first[first.len() - 1];
    assert!(parallel[parallel.len() - 1].abs() < 0.5, "{parallel:?}");
    assert!(turned > 15.0 && turned < 60.0, "{first:?}");
    assert_eq!(*e.targets(), e.world().targets());
    assert!((e.targets()[robot.legs[0].hip_yaw] - open[robot.legs[0].hip_yaw]).abs() < 1e-12);
    // An episode moves the robot; the next reset puts it back exactly.
    for _ in 0..5 {
        let a = e.action_mask().allowed().next().unwrap();
        if e.step(a).unwrap().done() {
            break;
        }
    }
    assert_eq!(e.reset(Some(0)).unwrap(), first);
}

#[test]
fn a_start_posture_the_robot_falls_from_is_refused() {
    // Both hips pitched 80° forward, the knees straight: the torso tips over.
    let mut e = env_for(PoseTarget::turning(23).unwrap(), PoseTaskConfig::default());
    let robot = e.world().robot().clone();
    let mut bowed = robot.stand_init;
    for leg in &robot.legs {
        bowed[leg.hip_pitch] = -80f64.to_radians();
        bowed[leg.knee_pitch] = 0.0;
    }
    let err = e.start_from(13, &bowed).unwrap_err().to_string();
    assert!(err.contains("pose 23") && err.contains("pose 13"), "{err}");
}
