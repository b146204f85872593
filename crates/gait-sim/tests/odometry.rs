//! Odometry's stance point: a foot that twists or rolls on the floor turns about the
//! point that carries its load, and odometry about the centre of pressure follows it.

use std::path::Path;

use gait_robot::{FsrReading, RobotModel};
use gait_sim::{Odometry, Sensors, SimConfig, StancePoint, World};

fn nao() -> RobotModel {
    RobotModel::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml"))
        .unwrap()
}

/// The readings of the robot at StandInit on its left foot alone, the torso at `yaw`
/// and `pitch` (radians), the left foot's centre of pressure at `zmp` (the paper's
/// frame, metres from the sensors' centre; None: too light a load for one).
fn on_left_foot(world: &mut World, yaw: f64, pitch: f64, zmp: Option<[f64; 2]>) -> Sensors {
    let mut s = world.sense();
    s.joints = world.robot().stand_init;
    s.imu.yaw = yaw;
    s.imu.angle_x = 0.0;
    s.imu.angle_y = pitch;
    s.fsr = [FsrReading([10.0; 4]), FsrReading([0.0; 4])];
    s.zmp = [zmp, None];
    s
}

/// Feeds `odometry` the left foot turning from 0 to `yaw` and `pitch` in ten readings;
/// returns where odometry puts the left ankle and the sole point under `zmp`, first
/// and last, in its frame.
fn turn_on_left_foot(
    odometry: &mut Odometry,
    yaw: f64,
    pitch: f64,
    zmp: Option<[f64; 2]>,
) -> [[[f64; 3]; 2]; 2] {
    let robot = nao();
    let mut world = World::new(&robot, SimConfig::default()).unwrap();
    let point = robot.fsr[0].paper_to_foot(zmp.unwrap_or([0.0; 2]));
    let local = [point[0], point[1], -robot.leg_geometry.foot_height];
    let mut seen = Vec::new();
    for k in 0..=10 {
        let f = k as f64 / 10.0;
        let s = on_left_foot(&mut world, f * yaw, f * pitch, zmp);
        odometry.update(&mut world, &s);
        let (_, frames) = world.feet_frames_from_torso(&s);
        let m = frames[0];
        let ankle = odometry.feet_position()[0];
        let sole = [0, 1, 2].map(|r| {
            ankle[r] + m[3 * r] * local[0] + m[3 * r + 1] * local[1] + m[3 * r + 2] * local[2]
        });
        seen.push([ankle, sole]);
    }
    [seen[0], seen[10]]
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[test]
fn a_foot_that_twists_about_its_toe_moves_its_ankle_by_pressure_odometry() {
    // The load under the toe, 5 cm ahead of the sensors' centre; a 30° twist.
    let zmp = Some([0.0, 0.05]);
    let twist = 30f64.to_radians();
    let mut pressure = Odometry::about(StancePoint::Pressure);
    let [before, after] = turn_on_left_foot(&mut pressure, twist, 0.0, zmp);
    // The point under the load stays; the ankle swings about it.
    assert!(distance(before[1], after[1]) < 1e-9, "{before:?} {after:?}");
    assert!(distance(before[0], after[0]) > 0.02, "{before:?} {after:?}");
    // About the ankle, the ankle stays and the point under the load swings.
    let mut ankle = Odometry::new();
    assert_eq!(ankle.stance_point(), StancePoint::Ankle);
    let [before, after] = turn_on_left_foot(&mut ankle, twist, 0.0, zmp);
    assert!(distance(before[0], after[0]) < 1e-9, "{before:?} {after:?}");
    assert!(distance(before[1], after[1]) > 0.02, "{before:?} {after:?}");
}

#[test]
fn a_foot_that_rolls_onto_its_toe_turns_about_the_sole() {
    // Pitched 15° forward onto the toe: the ankle rises and moves ahead of the toe's
    // point, which stays on the floor.
    let zmp = Some([0.0, 0.05]);
    let mut pressure = Odometry::about(StancePoint::Pressure);
    let [before, after] = turn_on_left_foot(&mut pressure, 0.0, 15f64.to_radians(), zmp);
    assert!(distance(before[1], after[1]) < 1e-9, "{before:?} {after:?}");
    assert!(after[0][2] > before[0][2] + 0.005, "{before:?} {after:?}");
}

#[test]
fn without_a_centre_of_pressure_the_ankle_stands_still() {
    let mut pressure = Odometry::about(StancePoint::Pressure);
    let [before, after] = turn_on_left_foot(&mut pressure, 30f64.to_radians(), 0.0, None);
    assert!(distance(before[0], after[0]) < 1e-9, "{before:?} {after:?}");
}
