//! Odometry against ground truth over 2 m of the ZMP engine's walk.

use std::path::Path;

use gait_robot::RobotModel;
use gait_runs::baseline::BaselineGait;
use gait_runs::eval::Gait;
use gait_sim::{Odometry, SimConfig, StancePoint, World};

fn nao() -> RobotModel {
    RobotModel::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml"))
        .unwrap()
}

/// Walks `mode` for `seconds`, updating odometry about `point` at every control tick; returns the
/// odometry's and the ground truth's forward torso displacement, the steps odometry
/// counted, and the feet midpoint's forward displacement by odometry and by ground
/// truth.
fn walk(mode: &str, seconds: f64, point: StancePoint) -> (f64, f64, u32, [f64; 2]) {
    let robot = nao();
    // The sonars' wall out of the way: 2 m of walking would run into the default one.
    let sim = SimConfig {
        wall_distance_m: 4.0,
        ..SimConfig::default()
    };
    let mut world = World::new(&robot, sim).unwrap();
    let mut gait = BaselineGait::preset(mode, &robot, seconds).unwrap();
    let steps = world.config().steps_per(gait.control_dt_s(), "dt").unwrap();
    let start = world.ground_truth().torso_pos;
    let feet_x = |w: &World| {
        let t = w.ground_truth();
        (t.foot_pos[0][0] + t.foot_pos[1][0]) / 2.0
    };
    let feet_start = feet_x(&world);
    gait.start(&mut world).unwrap();
    let mut odometry = Odometry::about(point);
    let ticks = (seconds / gait.control_dt_s()).round() as usize;
    for _ in 0..ticks {
        let s = world.sense();
        odometry.update(&mut world, &s);
        gait.tick(&mut world, &s).unwrap();
        world.step_n(steps).unwrap();
    }
    let s = world.sense();
    odometry.update(&mut world, &s);
    let truth = world.ground_truth();
    assert!(!truth.fell, "the baseline fell");
    (
        odometry.forward_m(),
        truth.torso_pos[0] - start[0],
        odometry.steps(),
        [odometry.feet_forward_m(), feet_x(&world) - feet_start],
    )
}

#[test]
fn odometry_follows_two_metres_of_the_zmp_walk_within_5_percent() {
    for (mode, seconds, point) in [
        ("fast", 20.0, StancePoint::Ankle),
        ("normal", 27.0, StancePoint::Ankle),
        ("fast", 20.0, StancePoint::Pressure),
        ("normal", 27.0, StancePoint::Pressure),
    ] {
        let (odo, truth, steps, [feet_odo, feet_truth]) = walk(mode, seconds, point);
        eprintln!(
            "{mode} about the {point:?}: odometry {odo:.4} m, ground truth {truth:.4} m, {steps} stance changes"
        );
        assert!(truth > 2.0, "{mode} walked only {truth:.3} m");
        assert!(
            (odo - truth).abs() < 0.05 * truth,
            "{mode}: odometry {odo:.4} m against {truth:.4} m"
        );
        assert!(steps > 20, "{mode}: {steps} stance changes");
        eprintln!("{mode}: feet by odometry {feet_odo:.4} m, by ground truth {feet_truth:.4} m");
        assert!(
            (feet_odo - feet_truth).abs() < 0.05 * feet_truth,
            "{mode}: the feet by odometry {feet_odo:.4} m against {feet_truth:.4} m"
        );
    }
}

#[test]
fn odometry_stands_still_while_the_robot_does() {
    let robot = nao();
    let mut world = World::new(&robot, SimConfig::default()).unwrap();
    let mut odometry = Odometry::new();
    for _ in 0..100 {
        let s = world.sense();
        odometry.update(&mut world, &s);
        world.step_n(10).unwrap();
    }
    let p = odometry.torso_position();
    assert!(p.iter().all(|v| v.abs() < 0.005), "{p:?}");
}
