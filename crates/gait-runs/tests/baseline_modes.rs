//! The closed-loop baseline modes in the simulator: they walk, the walk by velocity
//! stops before the wall its sonars see, and the joint-load report reads the servos.

use std::path::Path;

use gait_robot::RobotModel;
use gait_runs::baseline::load::joint_load;
use gait_runs::baseline::{ALL_MODES, BaselineGait, gait_named};
use gait_runs::eval::{TrialConfig, evaluate};
use gait_runs::gaits::GaitSpec;
use gait_sim::SimConfig;

fn nao() -> RobotModel {
    RobotModel::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml"))
        .unwrap()
}

#[test]
fn every_mode_is_a_gait_and_walks_its_way_without_falling() {
    let robot = nao();
    let config = TrialConfig {
        trials: 1,
        seconds: 4.0,
        start_perturbation_deg: 2.0,
        ..TrialConfig::default()
    };
    let sim = SimConfig {
        wall_distance_m: 3.0,
        ..SimConfig::default()
    };
    for mode in ALL_MODES {
        GaitSpec::parse(&format!("baseline:{mode}")).unwrap();
        let mut gait = BaselineGait::preset(mode, &robot, config.seconds).unwrap();
        let t = evaluate(&mut gait, &robot, &sim, &config, &mut |_| {})
            .unwrap()
            .rows[0]
            .clone();
        assert!(!t.fell, "{mode}: {t:?}");
        match mode {
            "side" => assert!(t.lateral_m > 0.1, "{mode}: {t:?}"),
            "turn" => assert!(t.turned_deg > 60.0, "{mode}: {t:?}"),
            _ => assert!(t.distance_m > 0.15, "{mode}: {t:?}"),
        }
    }
    assert!(gait_named("slow", &robot, 1.0).is_err());
}

#[test]
fn a_walk_by_velocity_stops_before_the_wall() {
    let robot = nao();
    let config = TrialConfig {
        trials: 1,
        seconds: 12.0,
        ..TrialConfig::default()
    };
    let sim = SimConfig {
        wall_distance_m: 1.0,
        ..SimConfig::default()
    };
    let mut gait = BaselineGait::preset("quick", &robot, config.seconds).unwrap();
    let t = evaluate(&mut gait, &robot, &sim, &config, &mut |_| {})
        .unwrap()
        .rows[0]
        .clone();
    // The chest stops 0.4 m from the wall or a little nearer (one step more), never
    // against it, and the robot stands.
    assert!(!t.fell, "{t:?}");
    assert!(t.distance_m > 0.4 && t.distance_m < 0.8, "{t:?}");
}

#[test]
fn the_load_report_finds_fast_at_its_torque_limit_and_normal_inside_it() {
    let robot = nao();
    let sim = SimConfig::default();
    let load = |mode: &str| {
        let mut gait = gait_named(mode, &robot, 5.0).unwrap();
        joint_load(&mut gait, &robot, &sim, 2.0, 3.6).unwrap()
    };
    let (fast, normal) = (load("fast"), load("normal"));
    assert!(!fast.fell && !normal.fell);
    // Eleven leg joints: RHipYawPitch follows LHipYawPitch's motor.
    assert_eq!(fast.joints.len(), 11);
    let hip = |r: &gait_runs::baseline::load::LoadReport| {
        r.joints
            .iter()
            .find(|j| j.joint == "LHipPitch")
            .unwrap()
            .clone()
    };
    let (f, n) = (hip(&fast), hip(&normal));
    assert_eq!(
        (f.speed_rating_rad_s, f.torque_rating_nm),
        (Some(6.40239), 3.023)
    );
    assert!(
        f.commanded_rad_s > n.commanded_rad_s && f.commanded_rad_s < 6.40,
        "{f:?}"
    );
    assert!(f.measured_rad_s < f.commanded_rad_s, "{f:?}");
    assert!(
        f.saturated_pct > 1.0 && n.saturated_pct == 0.0,
        "{f:?} {n:?}"
    );
    assert!(f.torque_nm <= f.torque_rating_nm + 1e-12, "{f:?}");
}
