//! The walk environment against the contract, and its rewards.

use std::path::Path;

use gait_env::{Env, check_env};
use gait_robot::{JointId, Joints, RobotModel};
use gait_sim::{SimConfig, World};
use gait_tasks::activity::{
    ActivityKind, Goals, HELLO, Measure, ProgressWeights, Reading, SIT_DOWN, STAND_UP, TURN_LEFT,
    TURN_RIGHT, WALK_BACKWARD,
};
use gait_tasks::{
    Activity, DistanceFrom, FallDetection, LibraryPose, PoseLibrary, PoseRegion, Shaping, Side,
    WalkEnv, WalkInfo, WalkObservation, WalkTaskConfig,
};

/// The shipped NAO's joint named `name`.
fn joint(name: &str) -> JointId {
    robot().joint(name).unwrap()
}

fn robot() -> RobotModel {
    RobotModel::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml"))
        .unwrap()
}

/// Three poses: StandInit, and StandInit leaning on the ankles by `lean_deg` both ways.
fn library(robot: &RobotModel, lean_deg: f64) -> PoseLibrary {
    let pose = [0.0, -lean_deg, lean_deg]
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let mut t = robot.stand_init;
            t[joint("LAnklePitch")] += d.to_radians();
            t[joint("RAnklePitch")] += d.to_radians();
            LibraryPose {
                id: i as u8 + 1,
                foot: Side::Right,
                region: PoseRegion {
                    x_cm: [-1.0, 1.0],
                    y_cm: [-1.0, 1.0],
                },
                step: None,
                torso_cm: None,
                hand: None,
                found: true,
                iterations: 0,
                zmp_cm: None,
                joint_deg: LibraryPose::joint_deg_from(robot, &t),
            }
        })
        .collect();
    PoseLibrary {
        robot: robot.name.clone(),
        preset: "test".into(),
        pose,
        mirrored: false,
    }
}

fn env(lean_deg: f64, config: WalkTaskConfig) -> WalkEnv {
    let r = robot();
    env_on(&r, &library(&r, lean_deg), config).unwrap()
}

/// The walk task of `config` on a world of `robot`, acting with `library`.
fn env_on(
    robot: &RobotModel,
    library: &PoseLibrary,
    config: WalkTaskConfig,
) -> Result<WalkEnv, gait_tasks::TaskError> {
    let world = World::new(robot, SimConfig::default()).unwrap();
    WalkEnv::new(world, library, config, FallDetection::GroundTruth)
}

#[test]
fn walk_env_passes_check_env() {
    let mut e = env(
        5.0,
        WalkTaskConfig {
            max_episode_steps: 20,
            ..WalkTaskConfig::default()
        },
    );
    assert_eq!(e.observation_space().dim(), 11);
    assert_eq!(e.action_space().n(), 3);
    check_env(&mut e, 3, 40).unwrap();
}

#[test]
fn the_observation_is_the_papers_state() {
    let mut e = env(5.0, WalkTaskConfig::default());
    let obs = e.reset(Some(0)).unwrap();
    let r = robot();
    assert!(
        (obs[1] as f64 - r.stand_init[joint("LKneePitch")]).abs() < 0.02,
        "{obs:?}"
    );
    // Sonars see the wall 0.5 m ahead of the torso (the transducers sit 5 cm ahead of it).
    assert!(
        (obs[8] - 0.44).abs() < 0.02 && (obs[9] - 0.44).abs() < 0.02,
        "{obs:?}"
    );
    assert_eq!(obs[10], 1.0);
}

#[test]
fn standing_still_truncates_without_reward() {
    let mut e = env(
        5.0,
        WalkTaskConfig {
            max_episode_steps: 5,
            ..WalkTaskConfig::default()
        },
    );
    e.reset(Some(0)).unwrap();
    let mut last = None;
    for _ in 0..5 {
        last = Some(e.step(0).unwrap());
    }
    let s = last.unwrap();
    assert!(s.truncated && !s.terminated);
    assert_eq!(s.reward.total(), 0.0);
    assert!(s.info.truth_distance_m.abs() < 0.01);
    assert!(e.step(0).is_err(), "a step after the end needs a reset");
}

#[test]
fn toppling_backward_is_a_fall() {
    // A lean far beyond Table 1 topples the robot: the fall term pays -10. (Forward,
    // the chest would first come 8 cm closer to the wall: a lunge the sonars count.)
    let mut e = env(
        40.0,
        WalkTaskConfig {
            action_time_s: 0.25,
            ..WalkTaskConfig::default()
        },
    );
    e.reset(Some(0)).unwrap();
    let mut last = None;
    for _ in 0..30 {
        let s = e.step(2).unwrap();
        let done = s.done();
        last = Some(s);
        if done {
            break;
        }
    }
    let s = last.unwrap();
    assert!(s.terminated, "{:?}", s.info);
    assert_eq!(s.reward.term("fall"), Some(-10.0));
}

#[test]
fn impossible_action_times_are_refused() {
    let r = robot();
    let config = WalkTaskConfig {
        action_time_s: 0.1234,
        ..WalkTaskConfig::default()
    };
    let err = env_on(&r, &library(&r, 5.0), config)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("action_time_s") && err.contains("0.1234"),
        "{err}"
    );
}

#[test]
fn a_lunge_gives_back_the_progress_it_was_paid() {
    // Leaning far forward brings the chest's sonars toward the wall (progress paid
    // step by step), then the robot falls: the terminal state has potential 0, so
    // the episode's progress, discounted as the shaping is, sums to zero.
    let mut e = env(
        40.0,
        WalkTaskConfig {
            action_time_s: 0.1,
            goal_hold_s: 1.0,
            goal_upright_deg: Some(5.0),
            progress_per_cm: 1.0,
            progress_discount: 0.9,
            ..WalkTaskConfig::default()
        },
    );
    e.reset(Some(0)).unwrap();
    let (mut paid, mut sum, mut last) = (0.0f32, 0.0f32, None);
    for t in 0..30 {
        let s = e.step(1).unwrap();
        let p = s.reward.term("progress").unwrap();
        paid = paid.max(p);
        sum += 0.9f32.powi(t) * p;
        let done = s.done();
        last = Some(s);
        if done {
            break;
        }
    }
    let s = last.unwrap();
    assert!(
        s.terminated && s.reward.term("fall") == Some(-10.0),
        "{:?}",
        s.info
    );
    assert!(paid > 0.5, "the lean was paid on the way: {paid}");
    assert!(sum.abs() < 1e-4, "discounted progress sums to {sum}");
}

/// The sonars' distance covered after holding the forward lean for 1 s.
fn distance_after_a_lean(distance_from: DistanceFrom) -> WalkInfo {
    let mut e = env(
        6.0,
        WalkTaskConfig {
            action_time_s: 0.1,
            distance_from,
            ..WalkTaskConfig::default()
        },
    );
    e.reset(Some(0)).unwrap();
    let mut info = None;
    for _ in 0..10 {
        let s = e.step(1).unwrap();
        assert!(!s.done(), "{:?}", s.info);
        info = Some(s.info);
    }
    info.unwrap()
}

#[test]
fn measured_from_the_feet_a_lean_covers_no_distance() {
    // Leaning on the ankles brings the chest, and its sonars, toward the wall while
    // the feet stay where they are.
    let chest = distance_after_a_lean(DistanceFrom::Chest);
    let feet = distance_after_a_lean(DistanceFrom::Feet);
    assert_eq!(chest.truth_distance_m, feet.truth_distance_m);
    assert!(chest.distance_m >= 0.02, "{chest:?}");
    assert!(feet.distance_m.abs() <= 0.011, "{feet:?}");
}

#[test]
fn by_odometry_a_lean_covers_no_distance_either() {
    let chest = distance_after_a_lean(DistanceFrom::Chest);
    let odometry = distance_after_a_lean(DistanceFrom::Odometry);
    assert!(odometry.distance_m.abs() <= 0.005, "{odometry:?}");
    assert!(chest.distance_m - odometry.distance_m >= 0.015);
}

/// The course of the `gait` preset, shortened: 2 m by odometry, 2 s at most.
fn course() -> WalkTaskConfig {
    WalkTaskConfig {
        action_time_s: 0.2,
        distance_from: DistanceFrom::Odometry,
        goal_distance_m: 2.0,
        observation: WalkObservation::Gait,
        shaping: Shaping::Distance,
        progress_per_cm: 1.0,
        reward_per_s: -1.0,
        goal_upright_deg: Some(10.0),
        max_episode_s: Some(2.0),
        ..WalkTaskConfig::default()
    }
}

#[test]
fn a_course_observes_no_distance_and_passes_check_env() {
    let mut e = env(5.0, course());
    assert_eq!(e.id().to_string(), "NaoWalkCourse-v1");
    assert_eq!(e.observation_space().dim(), 17);
    let obs = e.reset(Some(0)).unwrap();
    // StandInit: upright, both feet loaded about half each, no sonar value anywhere.
    assert!(obs[10].abs() < 0.02 && obs[11].abs() < 0.02, "{obs:?}");
    assert!((obs[15] + obs[16] - 1.0).abs() < 0.1, "{obs:?}");
    check_env(&mut e, 2, 30).unwrap();
    // Where the wall stands changes nothing in it: no sonar reading is observed.
    let r = robot();
    let far = SimConfig {
        wall_distance_m: 1.5,
        ..SimConfig::default()
    };
    let mut far = WalkEnv::new(
        World::new(&r, far).unwrap(),
        &library(&r, 5.0),
        course(),
        FallDetection::GroundTruth,
    )
    .unwrap();
    assert_eq!(far.reset(Some(0)).unwrap(), obs);
}

#[test]
fn a_course_can_observe_the_pose_last_commanded() {
    let with_action = WalkTaskConfig {
        observation: WalkObservation::GaitAction,
        ..course()
    };
    let (mut plain, mut e) = (env(5.0, course()), env(5.0, with_action));
    assert_eq!(e.id().to_string(), "NaoWalkCourseAction-v1");
    // The course's 17 values and one a pose of the 3-pose library, bounded by [0, 1].
    assert_eq!(e.observation_space().dim(), 20);
    let (low, high) = (&e.observation_space().low, &e.observation_space().high);
    assert_eq!((&low[17..], &high[17..]), (&[0.0; 3][..], &[1.0; 3][..]));
    let first = e.reset(Some(0)).unwrap();
    assert_eq!(&first[..17], &plain.reset(Some(0)).unwrap()[..]);
    assert_eq!(&first[17..], &[0.0; 3], "no pose commanded yet");
    for a in [2, 0, 2, 1] {
        let (s, p) = (e.step(a).unwrap(), plain.step(a).unwrap());
        assert_eq!(&s.observation[..17], &p.observation[..], "the same physics");
        let mut one_hot = [0.0; 3];
        one_hot[a] = 1.0;
        assert_eq!(&s.observation[17..], &one_hot);
    }
    // A new episode forgets the last one's pose.
    assert_eq!(&e.reset(Some(1)).unwrap()[17..], &[0.0; 3]);
    check_env(&mut e, 2, 30).unwrap();
}

#[test]
fn a_course_is_timed_in_seconds_and_costs_time() {
    // Standing still for the 2 s limit: 10 steps at 0.2 s, each costing 0.2 and paying
    // (about) no progress.
    let mut e = env(5.0, course());
    e.reset(Some(0)).unwrap();
    let mut steps = 0;
    loop {
        let s = e.step(0).unwrap();
        steps += 1;
        assert!((s.reward.term("time").unwrap() + 0.2).abs() < 1e-6);
        assert!(
            s.reward.term("progress").unwrap().abs() < 0.2,
            "{:?}",
            s.reward
        );
        if s.done() {
            assert!(s.truncated && !s.terminated, "{:?}", s.info);
            break;
        }
    }
    assert_eq!(steps, 10);
    // Longer than the sonars can measure is refused by the sonars alone.
    let r = robot();
    let sonar = WalkTaskConfig {
        distance_from: DistanceFrom::Feet,
        ..course()
    };
    let err = env_on(&r, &library(&r, 5.0), sonar).err().unwrap();
    assert!(err.to_string().contains("walk.goal_distance_m"), "{err}");
}

#[test]
fn progress_is_off_by_default_and_checked() {
    let mut e = env(5.0, WalkTaskConfig::default());
    e.reset(Some(0)).unwrap();
    assert_eq!(e.step(0).unwrap().reward.term("progress"), None);
    let r = robot();
    let config = WalkTaskConfig {
        progress_per_cm: -1.0,
        ..WalkTaskConfig::default()
    };
    let err = env_on(&r, &library(&r, 5.0), config)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("walk.progress_per_cm") && err.contains("-1"),
        "{err}"
    );
    let config = WalkTaskConfig {
        progress_discount: 1.5,
        ..WalkTaskConfig::default()
    };
    let err = env_on(&r, &library(&r, 5.0), config)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("walk.progress_discount") && err.contains("1.5"),
        "{err}"
    );
}

#[test]
fn a_perturbed_start_depends_on_the_seed_alone_and_passes_check_env() {
    let perturbed = WalkTaskConfig {
        start_perturbation_deg: 2.0,
        ..WalkTaskConfig::default()
    };
    let mut e = env(3.0, perturbed.clone());
    let a = e.reset(Some(7)).unwrap();
    let b = e.reset(Some(7)).unwrap();
    let c = e.reset(Some(8)).unwrap();
    assert_eq!(a, b, "the same seed gives the same start");
    assert_ne!(a, c, "another seed gives another start");
    let nominal = env(3.0, WalkTaskConfig::default()).reset(Some(7)).unwrap();
    // The measured leg joints (the first 8 values) moved by up to 2 degrees.
    let moved = (0..8)
        .map(|i| (a[i] - nominal[i]).abs())
        .fold(0.0_f32, f32::max);
    assert!(
        moved > 0.1_f32.to_radians() && moved < 3.0_f32.to_radians(),
        "largest joint offset {moved} rad"
    );
    check_env(&mut e, 3, 40).unwrap();
    let bad = WalkTaskConfig {
        start_perturbation_deg: 30.0,
        ..WalkTaskConfig::default()
    };
    let r = robot();
    let err = env_on(&r, &library(&r, 3.0), bad)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("start_perturbation_deg = 30"), "{err}");
}

#[test]
fn each_episode_may_draw_its_servos_stiffness_from_its_seed() {
    let config = WalkTaskConfig {
        stiffness_spread_pct: 10.0,
        ..WalkTaskConfig::default()
    };
    let mut e = env(0.0, config.clone());
    let mut stiffness = |seed| {
        e.reset(Some(seed)).unwrap();
        e.world().config().servo_stiffness_scale
    };
    let (a, b, a_again) = (stiffness(1), stiffness(2), stiffness(1));
    assert_eq!(a, a_again, "one seed, one stiffness");
    assert_ne!(a, b);
    let drawn: Vec<f64> = (0..40).map(&mut stiffness).collect();
    assert!(drawn.iter().all(|k| (0.9..=1.1).contains(k)), "{drawn:?}");
    assert!(
        drawn.iter().any(|k| *k < 0.95) && drawn.iter().any(|k| *k > 1.05),
        "{drawn:?}"
    );
    assert_episodes_repeat_by_seed(&mut e);
    // Without a spread the simulation's stiffness stays.
    let mut plain = env(0.0, WalkTaskConfig::default());
    plain.reset(Some(1)).unwrap();
    assert_eq!(plain.world().config().servo_stiffness_scale, 1.0);
    // And a spread past 50 % is refused, naming the field.
    let wild = WalkTaskConfig {
        stiffness_spread_pct: 60.0,
        ..WalkTaskConfig::default()
    };
    let err = wild
        .validate(&SimConfig::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("walk.stiffness_spread_pct"), "{err}");
}

#[test]
fn each_episode_may_draw_its_terrain_from_its_seed() {
    use gait_sim::{Surface, Terrain};
    let ramp = Terrain {
        name: "ramp".into(),
        surface: Surface::Ramp {
            slope_deg: 4.0,
            start_m: 0.3,
            length_m: 4.0,
        },
        ..Terrain::default()
    };
    let bumps = Terrain {
        name: "bumps".into(),
        surface: Surface::Bumps {
            max_height_m: 0.01,
            start_m: 0.2,
            spacing_m: 0.05,
            seed: 0,
        },
        ..Terrain::default()
    };
    let config = WalkTaskConfig {
        terrains: vec![Terrain::default(), ramp, bumps],
        ..WalkTaskConfig::default()
    };
    let mut e = env(0.0, config);
    let mut drawn = |seed| {
        e.reset(Some(seed)).unwrap();
        e.world().config().terrain.clone()
    };
    assert_eq!(drawn(3), drawn(3), "one seed, one terrain");
    let all: Vec<Terrain> = (0..30).map(&mut drawn).collect();
    for name in ["flat", "ramp", "bumps"] {
        assert!(all.iter().any(|t| t.name == name), "{name} never drawn");
    }
    // Bumps of their own each episode.
    let seeds: std::collections::BTreeSet<u64> = all
        .iter()
        .filter_map(|t| match t.surface {
            Surface::Bumps { seed, .. } => Some(seed),
            _ => None,
        })
        .collect();
    assert!(seeds.len() > 1, "{seeds:?}");
    assert_episodes_repeat_by_seed(&mut e);
}

/// An episode of the same seed is the same episode, whatever ran before it (for an
/// environment that rebuilds its world between episodes).
fn assert_episodes_repeat_by_seed(e: &mut WalkEnv) {
    let mut run = |seed| {
        let mut obs = e.reset(Some(seed)).unwrap();
        for a in [1, 2, 1, 2] {
            obs = e.step(a).unwrap().observation;
        }
        obs
    };
    let first = run(7);
    run(8);
    assert_eq!(first, run(7));
}

/// The infos of the actions `actions` of an episode of `config` (seed 0), with each
/// step's reward terms.
fn episode(config: WalkTaskConfig, actions: &[usize]) -> Vec<(WalkInfo, gait_env::Reward, bool)> {
    let r = robot();
    episode_on(&library(&r, 5.0), config, actions)
}

/// [`episode`] acting with `library`.
fn episode_on(
    library: &PoseLibrary,
    config: WalkTaskConfig,
    actions: &[usize],
) -> Vec<(WalkInfo, gait_env::Reward, bool)> {
    let mut e = env_on(&robot(), library, config).unwrap();
    e.reset(Some(0)).unwrap();
    let mut out = Vec::new();
    for &a in actions {
        let s = e.step(a).unwrap();
        let done = s.done();
        out.push((s.info, s.reward, s.terminated));
        if done {
            break;
        }
    }
    out
}

#[test]
fn a_ramped_action_moves_the_targets_over_its_ramp_and_holds_them_there() {
    let r = robot();
    let lib = library(&r, 5.0);
    let ramped = WalkTaskConfig {
        action_ramp_s: 0.1,
        ..course()
    };
    let mut e = env_on(&r, &lib, ramped.clone()).unwrap();
    e.reset(Some(0)).unwrap();
    let before = e.world().targets();
    e.step(1).unwrap();
    let pose = e.poses()[1];
    // The ramp ends inside the 0.2 s action: the pose's targets, held (to the
    // rounding of the ramp's last share).
    let close = |a: Joints<f64>, b: Joints<f64>| a.ids().all(|j| (a[j] - b[j]).abs() < 1e-12);
    assert!(close(e.world().targets(), r.clamped(&pose)));
    assert!(!close(before, pose));
    // The same actions sent at once walk otherwise; the ramp's are repeatable.
    let actions = [1, 2, 1, 2, 1];
    let (at_once, glided) = (
        episode(course(), &actions),
        episode(ramped.clone(), &actions),
    );
    let moved = |s: &[(WalkInfo, gait_env::Reward, bool)]| s.last().unwrap().0.truth_distance_m;
    assert_eq!(moved(&episode(ramped.clone(), &actions)), moved(&glided));
    assert_ne!(moved(&at_once), moved(&glided));
    // Sent mid-ramp by hand, a pose ends the ramp where it is.
    let mut w = World::new(&r, SimConfig::default()).unwrap();
    ramped.send_pose(&mut w, &pose);
    w.step_n(10).unwrap();
    let mid = w.targets();
    assert!(!close(mid, before) && !close(mid, r.clamped(&pose)));
    WalkTaskConfig::default().send_pose(&mut w, &before);
    assert_eq!(w.targets(), before);
}

#[test]
fn a_walk_backward_counts_what_a_walk_forward_counts_the_other_way() {
    let actions = [1, 2, 1, 2, 0, 1, 2, 1];
    let forward = episode(course(), &actions);
    let backward = episode(
        WalkTaskConfig {
            activity: WALK_BACKWARD,
            ..course()
        },
        &actions,
    );
    assert_eq!(forward.len(), backward.len());
    for ((f, fr, _), (b, br, _)) in forward.iter().zip(&backward) {
        // The same physics (the activity changes what is measured, not what happens).
        assert_eq!(f.truth_distance_m, b.truth_distance_m);
        assert_eq!(f.turned_deg, b.turned_deg);
        assert_eq!(b.distance_m, -f.distance_m, "{f:?} {b:?}");
        let (fp, bp) = (fr.term("progress").unwrap(), br.term("progress").unwrap());
        assert_eq!(bp, -fp);
        assert!(f.drift_m >= f.distance_m.abs() - 1e-9, "{f:?}");
    }
    // The drift and the turn are measured the same in both, and small for rocking.
    let last = &forward.last().unwrap().0;
    assert!(
        last.drift_m < 0.03 && last.turned_deg.abs() < 2.0,
        "{last:?}"
    );
}

#[test]
fn a_turn_pays_degrees_costs_no_heading_and_ends_when_the_feet_drift() {
    let turn = |drift_limit_m| WalkTaskConfig {
        activity: TURN_LEFT,
        progress_per_deg: 1.0,
        yaw_cost_per_deg_s: 0.1,
        drift_limit_m,
        ..course()
    };
    let actions = [1, 2, 1, 2, 1, 2, 1, 2];
    let steps = episode(turn(0.5), &actions);
    let mut turned = 0.0;
    for (info, reward, _) in &steps {
        // The progress term pays the degrees turned (upright steps of a rocking robot).
        let paid = reward.term("progress").unwrap() as f64;
        assert!(
            (paid - (info.turned_deg - turned)).abs() < 1e-3,
            "{paid} {info:?}"
        );
        turned = info.turned_deg;
        assert_eq!(reward.term("heading"), None, "a turn's yaw is no cost");
    }
    // A drift limit the rocking feet pass ends the episode as a deviation.
    let drifts: Vec<f64> = steps.iter().map(|s| s.0.drift_m).collect();
    let limit = drifts[3].max(1e-4);
    let short = episode(turn(limit), &actions);
    let (info, reward, terminated) = short.last().unwrap();
    assert!(*terminated && info.drift_m > limit, "{info:?} {drifts:?}");
    assert_eq!(reward.term("deviation"), Some(-10.0));
    // It ends at the first step whose drift passes the limit.
    let first = drifts.iter().position(|&d| d > limit).unwrap();
    assert_eq!(short.len(), first + 1, "{drifts:?}");
    // A cost of drifting charges each step for how far the feet stand from where they
    // stood, and changes nothing else.
    assert!(steps.iter().all(|s| s.1.term("drift").is_none()));
    assert!(drifts.iter().any(|&d| d > 1e-4), "{drifts:?}");
    let charged = episode(
        WalkTaskConfig {
            drift_cost_per_m_s: 50.0,
            ..turn(0.5)
        },
        &actions,
    );
    assert_eq!(charged.len(), steps.len());
    for ((info, reward, _), (free_info, free_reward, _)) in charged.iter().zip(&steps) {
        assert_eq!(info.drift_m, free_info.drift_m);
        assert_eq!(reward.term("progress"), free_reward.term("progress"));
        let cost = -reward.term("drift").unwrap() as f64;
        assert!(
            (cost - 50.0 * info.drift_m * 0.2).abs() < 1e-6,
            "{cost} {info:?}"
        );
    }
}

#[test]
fn a_turn_can_observe_where_each_foot_has_moved_as_its_drift_limit_reads_it() {
    let turn = |observe_drift| WalkTaskConfig {
        activity: TURN_LEFT,
        progress_per_deg: 1.0,
        drift_limit_m: 0.5,
        observe_drift,
        ..course()
    };
    let mut plain = env(5.0, turn(false));
    let mut seeing = env(5.0, turn(true));
    assert_eq!(seeing.observation_space().dim(), 17 + 4);
    let (seen, without) = (
        seeing.reset(Some(3)).unwrap(),
        plain.reset(Some(3)).unwrap(),
    );
    assert_eq!(seen[..17], without[..]);
    assert_eq!(seen[17..], [0.0; 4], "nothing has moved at the start");
    let mut moved = 0.0f32;
    for a in [1, 2, 1, 2, 1, 2, 1, 2] {
        let (s, p) = (seeing.step(a).unwrap(), plain.step(a).unwrap());
        // The same physics and the same sensors: only the observation grows.
        assert_eq!(s.observation[..17], p.observation[..]);
        assert_eq!(s.info.drift_m, p.info.drift_m);
        // The farther foot is the drift the limit reads.
        let feet = &s.observation[17..];
        let far = feet[0].hypot(feet[1]).max(feet[2].hypot(feet[3]));
        assert!(
            (f64::from(far) - s.info.drift_m).abs() < 1e-6,
            "{feet:?} {:?}",
            s.info
        );
        moved = moved.max(far);
    }
    assert!(moved > 1e-4, "the rocking feet move: {moved}");
    check_env(&mut seeing, 3, 40).unwrap();
    // Only by odometry, and beside an observation of a course.
    for (config, rule) in [
        (
            WalkTaskConfig {
                distance_from: DistanceFrom::Chest,
                observation: WalkObservation::Gait,
                observe_drift: true,
                ..WalkTaskConfig::default()
            },
            "walk.observe_drift = true is read by odometry",
        ),
        (
            WalkTaskConfig {
                observation: WalkObservation::Paper,
                ..turn(true)
            },
            "walk.observe_drift = true is added to an observation of a course",
        ),
    ] {
        let err = config
            .validate(&SimConfig::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains(rule), "{err}");
    }
}

/// `library`'s three poses swaying sideways instead: both AnkleRolls `roll_deg` one
/// way and both HipRolls the other (the pelvis over one foot, the feet rolling).
fn sway_library(robot: &RobotModel, roll_deg: f64) -> PoseLibrary {
    let mut lib = library(robot, 0.0);
    for (pose, d) in lib.pose.iter_mut().zip([0.0, roll_deg, -roll_deg]) {
        let mut t = robot.stand_init;
        for side in ["L", "R"] {
            t[joint(&format!("{side}AnkleRoll"))] += f64::to_radians(d);
            t[joint(&format!("{side}HipRoll"))] -= f64::to_radians(d);
        }
        pose.joint_deg = LibraryPose::joint_deg_from(robot, &t);
    }
    lib
}

#[test]
fn a_walk_that_strays_from_its_line_has_deviated() {
    let actions = [1, 2, 1, 2, 1, 2, 1, 2];
    let walk = |off_course_limit_m| WalkTaskConfig {
        off_course_limit_m,
        ..course()
    };
    let sway = sway_library(&robot(), 8.0);
    let episode = |config: WalkTaskConfig| episode_on(&sway, config, &actions);
    // Without a limit (the paper's walk), the yaw alone limits it: swaying runs on.
    let free = episode(walk(None));
    assert_eq!(free.len(), actions.len());
    let strays: Vec<f64> = free.iter().map(|s| s.0.off_course_m.abs()).collect();
    assert!(strays.iter().all(|&d| d < 0.03), "{strays:?}");
    // Rocking moves the feet's midpoint a little: a limit it passes ends the walk at
    // the first step past it, as a deviation.
    let most = strays.iter().copied().fold(0.0, f64::max);
    assert!(most > 1e-3, "{strays:?}");
    let limit = most / 2.0;
    let first = strays.iter().position(|&d| d > limit).unwrap();
    let short = episode(walk(Some(limit)));
    let (info, reward, terminated) = short.last().unwrap();
    assert!(*terminated && info.off_course_m.abs() > limit, "{info:?}");
    assert_eq!(reward.term("deviation"), Some(-10.0));
    assert_eq!(short.len(), first + 1, "{strays:?}");
    // The same physics either way, step for step.
    for (a, b) in free.iter().zip(&short) {
        assert_eq!(a.0.off_course_m, b.0.off_course_m);
    }
    // A cost of the line charges each step for how far off it the feet stand.
    assert!(free.iter().all(|s| s.1.term("line").is_none()));
    let charged = episode(WalkTaskConfig {
        off_course_cost_per_m_s: 10.0,
        ..walk(None)
    });
    for ((info, reward, _), (free_info, ..)) in charged.iter().zip(&free) {
        assert_eq!(info.off_course_m, free_info.off_course_m);
        let cost = -reward.term("line").unwrap() as f64;
        assert!(
            (cost - 10.0 * info.off_course_m.abs() * 0.2).abs() < 1e-6,
            "{cost} {info:?}"
        );
    }
}

#[test]
fn activities_need_odometry_and_sane_goals() {
    let refused = |config: WalkTaskConfig, field: &str| {
        let err = config
            .validate(&SimConfig::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains(field), "{err}");
    };
    refused(
        WalkTaskConfig {
            activity: TURN_RIGHT,
            ..WalkTaskConfig::default()
        },
        "walk.activity = turn_right measures its progress by odometry",
    );
    refused(
        WalkTaskConfig {
            goal_turn_deg: 0.0,
            ..course()
        },
        "walk.goal_turn_deg = 0",
    );
    refused(
        WalkTaskConfig {
            drift_limit_m: 2.0,
            ..course()
        },
        "walk.drift_limit_m = 2",
    );
    refused(
        WalkTaskConfig {
            drift_cost_per_m_s: -1.0,
            ..course()
        },
        "walk.drift_cost_per_m_s = -1",
    );
    refused(
        WalkTaskConfig {
            action_ramp_s: 0.3,
            ..course()
        },
        "walk.action_ramp_s = 0.3",
    );
    refused(
        WalkTaskConfig {
            off_course_limit_m: Some(0.0),
            ..course()
        },
        "walk.off_course_limit_m = 0",
    );
    refused(
        WalkTaskConfig {
            off_course_limit_m: Some(0.3),
            ..WalkTaskConfig::default()
        },
        "walk.off_course_limit_m = 0.3 is read by odometry",
    );
    refused(
        WalkTaskConfig {
            progress_per_deg: -1.0,
            ..course()
        },
        "walk.progress_per_deg = -1",
    );
}

/// Two poses: StandInit (id 1) and a squat of `knee_deg` more knee, the hips and
/// ankles taking half each so that the torso stays upright (id 24).
fn squat_library(robot: &RobotModel, knee_deg: f64) -> PoseLibrary {
    let mut lib = library(robot, 0.0);
    lib.pose.truncate(1);
    let mut t = robot.stand_init;
    for side in ["L", "R"] {
        t[joint(&format!("{side}KneePitch"))] += knee_deg.to_radians();
        t[joint(&format!("{side}HipPitch"))] -= (knee_deg / 2.0).to_radians();
        t[joint(&format!("{side}AnklePitch"))] -= (knee_deg / 2.0).to_radians();
    }
    let mut squat = lib.pose[0].clone();
    squat.id = 24;
    squat.joint_deg = LibraryPose::joint_deg_from(robot, &t);
    lib.pose.push(squat);
    lib
}

fn posture_env(config: WalkTaskConfig) -> Result<WalkEnv, gait_tasks::TaskError> {
    let r = robot();
    env_on(&r, &squat_library(&r, 55.0), config)
}

fn posture(activity: Activity) -> WalkTaskConfig {
    WalkTaskConfig {
        activity,
        goal_hold_s: 1.0,
        max_episode_s: Some(6.0),
        ..course()
    }
}

#[test]
fn sitting_down_is_the_torso_lowered_and_held_and_standing_up_starts_crouched() {
    // Standing still does not sit: StandInit's torso is 0.268 m above the ankles.
    let mut e = posture_env(posture(SIT_DOWN)).unwrap();
    e.reset(Some(0)).unwrap();
    let stand = e.step(0).unwrap();
    assert!(!stand.done(), "{:?}", stand.info);
    assert!(
        (stand.info.torso_height_m - 0.268).abs() < 0.005,
        "{:?}",
        stand.info
    );
    assert!(stand.info.load.iter().all(|&l| l > 0.3), "{:?}", stand.info);
    // The squat lowers it under 0.21 m; the goal is paid once it has held 1 s.
    let mut paid = 0.0;
    let mut last = None;
    for _ in 0..20 {
        let s = e.step(1).unwrap();
        paid += s.reward.term("progress").unwrap();
        let done = s.done();
        last = Some(s);
        if done {
            break;
        }
    }
    let sat = last.unwrap();
    assert!(
        sat.terminated && sat.reward.term("goal") == Some(10.0),
        "{:?}",
        sat.info
    );
    assert!(sat.info.torso_height_m < 0.21, "{:?}", sat.info);
    // The progress paid is the centimetres the torso came down, by the robot's account.
    let lowered = 100.0 * (stand.info.torso_height_m - sat.info.torso_height_m);
    assert!((f64::from(paid) - lowered).abs() < 0.6, "{paid} {lowered}");
    let (done, goal) = e.progress(&sat.info);
    assert!(done >= goal && goal > 0.05, "{done} {goal}");

    // Standing up starts from the crouch (pose 24 held) and ends back at StandInit.
    let mut e = posture_env(WalkTaskConfig {
        start_pose: Some(24),
        ..posture(STAND_UP)
    })
    .unwrap();
    e.reset(Some(0)).unwrap();
    let low = e.step(1).unwrap();
    assert!(
        !low.done() && low.info.torso_height_m < 0.21,
        "{:?}",
        low.info
    );
    let up = (0..20)
        .map(|_| e.step(0).unwrap())
        .find(|s| s.done())
        .expect("it stands up");
    assert!(
        up.terminated && up.reward.term("goal") == Some(10.0),
        "{:?}",
        up.info
    );
    assert!(up.info.torso_height_m >= 0.26, "{:?}", up.info);
}

#[test]
fn a_start_pose_reached_once_and_put_back_is_the_pose_reached_again_bit_for_bit() {
    // Each episode from a start pose reaches it from StandInit once per environment
    // and puts the state reached back after: with noisy sensors and perturbed starts,
    // an episode is the same whether its environment simulated the way to the crouch
    // for it or for an episode before.
    let r = robot();
    let noisy = SimConfig {
        noise: gait_sim::SensorNoise {
            joint_rad: 0.002,
            fsr_n: 0.2,
            imu_angle_rad: 0.004,
            sonar_m: 0.0,
        },
        ..SimConfig::default()
    };
    let config = WalkTaskConfig {
        start_pose: Some(24),
        start_perturbation_deg: 2.0,
        ..posture(STAND_UP)
    };
    let env = || {
        WalkEnv::new(
            World::new(&r, noisy.clone()).unwrap(),
            &squat_library(&r, 55.0),
            config.clone(),
            FallDetection::GroundTruth,
        )
        .unwrap()
    };
    let episode = |e: &mut WalkEnv, seed: u64| {
        let mut seen = vec![format!("{:?}", e.reset(Some(seed)).unwrap())];
        for k in 0..12 {
            let s = e.step(k % 2).unwrap();
            seen.push(format!("{:?} {:?} {:?}", s.observation, s.reward, s.info));
            if s.done() {
                break;
            }
        }
        seen
    };
    let (mut fresh, mut warm) = (env(), env());
    let first = episode(&mut fresh, 7);
    episode(&mut warm, 3);
    let again = episode(&mut warm, 7);
    assert_eq!(first.len(), again.len());
    for (k, (a, b)) in first.iter().zip(&again).enumerate() {
        assert_eq!(a, b, "step {k} of the episode");
    }
    // The start is the crouch, perturbed: the two seeds begin apart.
    assert_ne!(episode(&mut warm, 3)[0], first[0]);
}

#[test]
fn a_start_pose_must_be_in_the_library_and_heights_must_be_sane() {
    let err = posture_env(WalkTaskConfig {
        start_pose: Some(7),
        ..posture(STAND_UP)
    })
    .err()
    .unwrap()
    .to_string();
    assert!(
        err.contains("walk.start_pose = 7") && err.contains("it has 1, 24"),
        "{err}"
    );
    let err = WalkTaskConfig {
        sit_height_m: -0.2,
        ..posture(SIT_DOWN)
    }
    .validate(&SimConfig::default())
    .unwrap_err()
    .to_string();
    assert!(err.contains("walk.sit_height_m = -0.2"), "{err}");
}

/// StandInit (id 1) and the three hello poses as `activities` learned them (ids
/// 25-27: the right arm raised, waved out, waved in).
fn hello_library(robot: &RobotModel) -> PoseLibrary {
    let mut lib = library(robot, 0.0);
    lib.pose.truncate(1);
    // ShoulderPitch, ShoulderRoll, ElbowRoll, degrees (ElbowYaw stays at StandInit's).
    for (id, [pitch, roll, elbow]) in [
        (25, [0.0, -15.69, 39.59]),
        (26, [-10.0, -75.69, 29.59]),
        (27, [10.0, -5.69, 79.59]),
    ] {
        let mut t = robot.stand_init;
        t[joint("RShoulderPitch")] = f64::to_radians(pitch);
        t[joint("RShoulderRoll")] = f64::to_radians(roll);
        t[joint("RElbowRoll")] = f64::to_radians(elbow);
        let mut pose = lib.pose[0].clone();
        pose.id = id;
        pose.joint_deg = LibraryPose::joint_deg_from(robot, &t);
        lib.pose.push(pose);
    }
    lib
}

#[test]
fn the_hello_gesture_counts_strokes_of_the_raised_hand_and_observes_them() {
    let r = robot();
    let config = WalkTaskConfig {
        activity: HELLO,
        // The learned out pose raises the hand to 16.2 cm, 0.2 cm over a raised
        // hand's 16, in 0.4 s.
        action_time_s: 0.4,
        progress_per_stroke: 2.0,
        goal_hold_s: 0.4,
        max_episode_s: Some(6.0),
        ..course()
    };
    let mut e = env_on(&r, &hello_library(&r), config.clone()).unwrap();
    // The course's 17 values, the hand's height and reach (metres) and the strokes.
    assert_eq!(e.observation_space().dim(), 20);
    let obs = e.reset(Some(0)).unwrap();
    assert!(obs[17] < 0.0 && obs[19] == 0.0, "the hand hangs: {obs:?}");
    // Raising the hand is no stroke; out, in, out are three, each paid 2.
    let raised = e.step(1).unwrap();
    assert_eq!(raised.info.strokes, 0);
    assert!(e.progress(&raised.info) == (0.0, 3.0));
    let mut last = raised;
    for (a, strokes) in [(2, 1), (3, 2), (2, 3)] {
        last = e.step(a).unwrap();
        assert_eq!(last.info.strokes, strokes, "{:?}", last.info);
        assert_eq!(last.reward.term("progress"), Some(2.0));
    }
    // Three strokes, both feet down: the last pose held 0.4 s, the goal.
    assert!(
        last.terminated && last.reward.term("goal") == Some(10.0),
        "{:?}",
        last.info
    );
    assert!((last.observation[19] - 1.0).abs() < 1e-6);
    // The same poses without the in: out twice is one stroke, and no goal.
    e.reset(Some(0)).unwrap();
    for a in [2, 1, 2] {
        let s = e.step(a).unwrap();
        assert!(!s.done() && s.info.strokes == 1, "{:?}", s.info);
    }
    // A robot that names no hands cannot wave.
    let mut handless = r.clone();
    handless.hand_bodies = None;
    let err = env_on(&handless, &hello_library(&r), config)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("walk.activity = hello") && err.contains("hand_bodies"),
        "{err}"
    );
}

#[test]
fn the_mirror_of_an_observation_is_what_the_mirrored_robot_observes() {
    let robot = robot();
    let mirror = robot.mirror.as_ref().unwrap();
    let config = WalkTaskConfig {
        observation: WalkObservation::GaitAction,
        ..course()
    };
    // Standing on the floor, leaning over the left foot and twisted at the hips (the
    // inertial unit rolls and yaws, the feet carry different loads), and the same in
    // the mirror image.
    let mut lean = robot.stand_init;
    for (name, deg) in [
        ("LHipRoll", 4.0),
        ("RHipRoll", 4.0),
        ("LAnkleRoll", -4.0),
        ("RAnkleRoll", -4.0),
        ("LHipYawPitch", -6.0),
        ("LKneePitch", 6.0),
        ("LHipPitch", -3.0),
        ("LAnklePitch", -3.0),
    ] {
        lean[joint(name)] += f64::to_radians(deg);
    }
    lean[joint("RHipYawPitch")] = lean[joint("LHipYawPitch")];
    let observe = |targets: &gait_robot::Joints<f64>| {
        let mut world = World::new(&robot, SimConfig::default()).unwrap();
        world.ramp_targets(targets, 0.5).unwrap();
        world.run_for(1.0).unwrap();
        let s = world.sense();
        let observer = gait_tasks::WalkObserver::new(&robot, &config, world.robot_weight_n(), 3);
        observer.observe(&s, Some(2))
    };
    let seen = observe(&lean);
    let mirrored = observe(&mirror.apply(&lean));
    let observer = gait_tasks::WalkObserver::new(&robot, &config, 50.0, 3);
    let map = observer.mirror(mirror).unwrap();
    assert_eq!(map.len(), seen.len());
    // Joints and angles within 3 mrad, rates within 0.02 rad/s, loads within 2 % of
    // the weight: the NAO's two sides differ by the data sheet's inertias.
    let tolerance = [3e-3; 13]
        .into_iter()
        .chain([0.02, 0.02, 0.02, 0.02])
        .chain([1e-9; 3]);
    for ((i, &(k, sign)), tol) in map.iter().enumerate().zip(tolerance) {
        assert!(
            (mirrored[i] - sign * seen[k]).abs() <= tol as f32,
            "value {i}: the mirrored robot reads {}, the mirror of the observation {}",
            mirrored[i],
            sign * seen[k]
        );
    }
    // The posture is lopsided enough for a wrong sign or place to show: it rolls, it
    // yaws, and its feet carry different loads.
    assert!(seen[10].abs() > 0.02 && seen[12].abs() > 0.01, "{seen:?}");
    assert!((seen[15] - seen[16]).abs() > 0.1, "{seen:?}");
    // The paper's observation (two sonars and a deviation flag) has no mirror here.
    let paper = gait_tasks::WalkObserver::new(&robot, &WalkTaskConfig::default(), 50.0, 3);
    assert_eq!(paper.mirror(mirror), None);
    // The feet's displacements change places, and their leftward parts sign.
    let drift = WalkTaskConfig {
        observe_drift: true,
        ..config
    };
    let observer = gait_tasks::WalkObserver::new(&robot, &drift, 50.0, 3);
    let state = gait_tasks::TaskState {
        feet_moved_m: [[0.01, 0.02], [0.03, -0.04]],
        ..Default::default()
    };
    let s = World::new(&robot, SimConfig::default()).unwrap().sense();
    let seen = observer.observe_task(&s, Some(2), &state);
    let image = gait_tasks::TaskState {
        feet_moved_m: [[0.03, 0.04], [0.01, -0.02]],
        ..Default::default()
    };
    let mirrored = observer.observe_task(&s, Some(2), &image);
    let map = observer.mirror(mirror).unwrap();
    assert_eq!(map.len(), seen.len());
    for (i, &(k, sign)) in map.iter().enumerate().skip(seen.len() - 4) {
        assert_eq!(mirrored[i], sign * seen[k], "value {i}");
    }
}

#[test]
fn an_episode_from_the_start_bank_begins_where_the_state_was_facing_its_way() {
    let r = robot();
    // A state away from StandInit: the swaying poses rocked a while, the robot
    // turned a little on its feet.
    let sway = sway_library(&r, 8.0);
    let config = WalkTaskConfig {
        activity: TURN_LEFT,
        progress_per_deg: 1.0,
        ..course()
    };
    let mut rocked = env_on(&r, &sway, config.clone()).unwrap();
    rocked.reset(Some(0)).unwrap();
    for a in [1, 2, 1, 2, 1, 2] {
        rocked.step(a).unwrap();
    }
    let state = rocked.world().snapshot();
    let yaw = rocked.world().ground_truth().yaw;
    let torso = rocked.world().ground_truth().torso_pos;
    assert!(yaw.abs() > 1e-4, "the rocking turned {yaw} rad");

    // Every episode starts from the bank: the world is the state, the yaw the policy
    // sees is measured from its heading, and the turn counts from there.
    let mut banked = env_on(&r, &sway, config.clone()).unwrap();
    banked.set_start_bank(vec![state], 1.0);
    let obs = banked.reset(Some(5)).unwrap();
    assert_eq!(banked.world().ground_truth().torso_pos, torso);
    assert_eq!(obs[12], 0.0, "the yaw seen at the start: {obs:?}");
    let step = banked.step(0).unwrap();
    assert!(step.info.turned_deg.abs() < 2.0, "{:?}", step.info);
    assert!(step.info.drift_m < 0.02, "{:?}", step.info);

    // With a share of 0 (or no bank) an episode starts from StandInit as before.
    let mut plain = env_on(&r, &sway, config.clone()).unwrap();
    let mut none = env_on(&r, &sway, config).unwrap();
    none.set_start_bank(vec![rocked.world().snapshot()], 0.0);
    assert_eq!(none.reset(Some(5)).unwrap(), plain.reset(Some(5)).unwrap());
    assert_eq!(
        none.world().ground_truth().torso_pos,
        plain.world().ground_truth().torso_pos
    );
}

#[test]
fn an_activity_commands_only_the_poses_it_lists() {
    let turn = |poses: Vec<u8>| WalkTaskConfig {
        activity: TURN_LEFT,
        drift_limit_m: 0.5,
        poses,
        ..course()
    };
    // The library holds poses 1-3: 1 and 3 are listed, 7 is not in it (not found).
    let mut e = env(5.0, turn(vec![3, 1, 7]));
    assert_eq!(
        e.action_space().n(),
        3,
        "one output a pose of the library still"
    );
    assert_eq!(e.action_mask().as_slice(), [true, false, true]);
    e.reset(Some(3)).unwrap();
    assert!(matches!(
        e.step(1),
        Err(gait_env::EnvError::MaskedAction { action: 1 })
    ));
    e.step(2).unwrap();
    // A masked action is refused and every other works, as check_env asks.
    check_env(&mut e, 3, 40).unwrap();
    // Every pose without a list.
    assert_eq!(env(5.0, turn(vec![])).action_mask().count_allowed(), 3);
    // A list of none of the library's poses, by its field and the poses there are.
    let r = robot();
    let err = env_on(&r, &library(&r, 5.0), turn(vec![7, 8]))
        .err()
        .expect("refused")
        .to_string();
    assert!(
        err.contains("walk.poses = [7, 8] names no pose of the library (it has 1, 2, 3)"),
        "{err}"
    );
    let err = turn(vec![1, 2, 1])
        .validate(&SimConfig::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("walk.poses[2] = 1 is listed twice"), "{err}");
}

/// The worked example of ARCHITECTURE.md: an activity is one type implementing
/// [`ActivityKind`]; registered by a line in `activity/mod.rs` it is found by name,
/// and the walk environment runs it as it is, unregistered here.
struct HalfSquat;

impl ActivityKind for HalfSquat {
    fn name(&self) -> &'static str {
        "half_squat"
    }
    fn measure(&self) -> Measure {
        Measure::Height { rises: false }
    }
    fn goal(&self, _: &Goals) -> f64 {
        0.24 // metres of the torso above the feet: StandInit's 0.268 less 3 cm
    }
    fn progress(&self, goals: &Goals, now: &Reading, start_height_m: f64) -> (f64, f64) {
        (
            start_height_m - now.torso_height_m,
            start_height_m - self.goal(goals),
        )
    }
    fn holds(&self) -> bool {
        true
    }
    fn at_goal(&self, goals: &Goals, now: &Reading) -> bool {
        now.torso_height_m <= self.goal(goals)
    }
    fn progress_weight(&self, weights: &ProgressWeights) -> (f32, f64) {
        (weights.per_cm, 100.0)
    }
}

#[test]
fn an_activity_is_one_type_and_the_walk_environment_runs_it() {
    let half_squat = Activity::of(&HalfSquat);
    assert_eq!(Activity::parse("half_squat"), None, "not registered here");
    assert!(half_squat.in_place() && half_squat.holds() && !half_squat.turns());
    let mut e = posture_env(posture(half_squat)).unwrap();
    e.reset(Some(0)).unwrap();
    // Standing still does not reach it.
    let stand = e.step(0).unwrap();
    assert!(!stand.done(), "{:?}", stand.info);
    // The squat lowers the torso past 0.24 m; the goal is paid once it has held 1 s.
    let mut last = None;
    for _ in 0..20 {
        let s = e.step(1).unwrap();
        let done = s.done();
        last = Some(s);
        if done {
            break;
        }
    }
    let squat = last.unwrap();
    assert!(
        squat.terminated && squat.reward.term("goal") == Some(10.0),
        "{:?}",
        squat.info
    );
    let (done, goal) = e.progress(&squat.info);
    assert!(
        done >= goal && (goal - 0.028).abs() < 0.005,
        "{done} {goal}"
    );
}
