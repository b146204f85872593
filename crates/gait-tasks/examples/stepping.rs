//! What do stepping postures look like to the robot's sensors?
//!
//! Commands, from StandInit, a lateral lean of `--lean` degrees (both AnkleRolls +,
//! both HipRolls -: positive shifts the pelvis over the left foot), then bends the
//! right leg's hip, knee and ankle pitch by `--hip`, `--knee` and `--ankle` degrees
//! (a swing leg lifted and placed ahead), as a ramp of `--ramp-ticks` 20 ms ticks
//! (25: 0.5 s; 1: a step), holds it `--hold`
//! seconds and prints, every 0.25 s, each foot's load as a share of m·g, its ZMP, and
//! the right foot's place relative to the left by forward kinematics of the encoders
//! (what the stepping pose targets read). It reads the robot's sensors only.
//!
//! `cargo run --release -p gait-tasks --example stepping -- [--lean 8] [--hip -10]
//! [--knee 20] [--ankle -10] [--hold 3]`

use std::path::Path;

use gait_robot::RobotModel;
use gait_sim::{SimConfig, World};

mod common;
use common::arg;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let lean: f64 = arg(&args, "--lean", 8.0);
    let hip: f64 = arg(&args, "--hip", -10.0);
    let knee: f64 = arg(&args, "--knee", 20.0);
    let ankle: f64 = arg(&args, "--ankle", -10.0);
    let roll: f64 = arg(&args, "--swing-roll", 0.0);
    let hold: f64 = arg(&args, "--hold", 3.0);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml");
    let robot = RobotModel::load(&root).expect("robot");
    let mut world = World::new(&robot, SimConfig::default()).expect("world");
    world.reset_with_seed(0);
    let [l, r] = robot.legs;
    let start = robot.stand_init;
    let mut goal = start;
    let d = f64::to_radians;
    goal[l.ankle_roll] += d(lean);
    goal[r.ankle_roll] += d(lean);
    goal[l.hip_roll] -= d(lean);
    goal[r.hip_roll] -= d(lean) - d(roll);
    goal[r.hip_pitch] += d(hip);
    goal[r.knee_pitch] += d(knee);
    goal[r.ankle_pitch] += d(ankle);
    let mg = world.robot_mass_kg() * 9.81;
    let ramp: usize = arg(&args, "--ramp-ticks", 25);
    for i in 1..=ramp {
        let f = i as f64 / ramp as f64;
        let t = start.map(|j, v| v + f * (goal[j] - v));
        world.set_targets_clamped(&t);
        world.run_for(0.02).unwrap();
    }
    let mut t = 0.0;
    while t <= hold + 1e-9 {
        let s = world.sense();
        let feet = world.feet_from_torso(&s);
        let load = [s.fsr[0].total() / mg, s.fsr[1].total() / mg];
        let zmp = s.zmp.map(|z| z.map(|[x, y]| [x * 100.0, y * 100.0]));
        println!(
            "t {t:4.2}  load L {:4.2} R {:4.2}  zmp L {:?} R {:?}  R-L ahead {:5.2} cm up {:5.2} cm  tilt x {:5.1} y {:5.1}",
            load[0],
            load[1],
            zmp[0].map(|[x, y]| format!("{x:5.2},{y:5.2}")),
            zmp[1].map(|[x, y]| format!("{x:5.2},{y:5.2}")),
            100.0 * (feet[1][0] - feet[0][0]),
            100.0 * (feet[1][2] - feet[0][2]),
            s.imu.angle_x.to_degrees(),
            s.imu.angle_y.to_degrees(),
        );
        world.run_for(0.25).unwrap();
        t += 0.25;
    }
    println!("fell (ground truth): {}", world.ground_truth().fell);
}
