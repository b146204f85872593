//! Where can the ZMP of a foot go with the base modules' joints?
//!
//! Samples joint configurations uniformly inside the limits of the controlled joints
//! (Table 1, and with `--rolls` also HipRoll and AnkleRoll in [-10, 10] deg), moves the
//! robot there from StandInit, lets it settle, and reports the range of each foot's
//! ZMP and how many samples landed in each of the paper's 12 pose regions.
//!
//! `cargo run --release -p gait-tasks --example reachability -- [--samples N] [--rolls]`

use std::path::Path;

use gait_robot::{ControlledJoint, JointId, Joints, RobotModel};
use gait_sim::{SimConfig, World};
use gait_tasks::PoseTarget;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let samples: usize = args
        .iter()
        .position(|a| a == "--samples")
        .map_or(300, |i| args[i + 1].parse().unwrap());
    let rolls = args.iter().any(|a| a == "--rolls");
    let toml = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml");
    let robot = RobotModel::load(toml).unwrap();
    let mut world = World::new(&robot, SimConfig::default()).unwrap();
    let mut joints: Vec<ControlledJoint> = robot.controlled.clone();
    if rolls {
        for j in [
            JointId::LHipRoll,
            JointId::RHipRoll,
            JointId::LAnkleRoll,
            JointId::RAnkleRoll,
        ] {
            joints.push(ControlledJoint {
                joint: j,
                min: -10f64.to_radians(),
                max: 10f64.to_radians(),
            });
        }
    }
    let targets = PoseTarget::all_paper();
    let mut hits = vec![0usize; 12];
    let mut range = [[
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ]; 2];
    let mut falls = 0;
    // A small deterministic generator (xorshift) keeps the example dependency-free.
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    let mut uniform = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..samples {
        world.reset();
        let start = world.targets();
        let mut goal: Joints<f64> = start;
        for c in &joints {
            goal[c.joint] = c.min + uniform() * (c.max - c.min);
        }
        for k in 1..=50 {
            let a = k as f64 / 50.0;
            world.set_targets_clamped(&Joints::from_fn(|j| start[j] + a * (goal[j] - start[j])));
            world.step_n(10).unwrap();
        }
        world.run_for(1.0).unwrap();
        if world.ground_truth().fell {
            falls += 1;
            continue;
        }
        let s = world.sense();
        for foot in 0..2 {
            if let Some([x, y]) = s.zmp[foot] {
                let (x, y) = (x * 100.0, y * 100.0);
                let r = &mut range[foot];
                r[0] = r[0].min(x);
                r[1] = r[1].max(x);
                r[2] = r[2].min(y);
                r[3] = r[3].max(y);
            }
        }
        for (i, t) in targets.iter().enumerate() {
            let foot = if t.id <= 6 { 1 } else { 0 };
            if s.zmp[foot].is_some_and(|[x, y]| t.region.contains([x * 100.0, y * 100.0])) {
                hits[i] += 1;
            }
        }
    }
    println!("samples {samples}, rolls {rolls}, falls {falls}");
    for (foot, name) in [(0, "left"), (1, "right")] {
        let r = range[foot];
        println!(
            "{name:5} ZMP x in [{:+.2}, {:+.2}] cm, y in [{:+.2}, {:+.2}] cm",
            r[0], r[1], r[2], r[3]
        );
    }
    for (i, t) in targets.iter().enumerate() {
        println!(
            "pose {:2}: {:4} samples in x {:?} y {:?}",
            t.id, hits[i], t.region.x_cm, t.region.y_cm
        );
    }
}
