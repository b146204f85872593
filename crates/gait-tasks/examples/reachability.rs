//! Where can the ZMP of a foot go with the base modules' joints?
//!
//! Samples joint configurations uniformly inside the limits of the controlled joints
//! (Table 1, and with `--rolls` also HipRoll and AnkleRoll in [-10, 10] deg), moves the
//! robot there from StandInit over 0.5 s, lets it settle for `--settle` seconds (1.5 by
//! default, the pose task's hold), and reports for each of the paper's 12 regions how
//! many standing samples landed in it and how close the nearest one came.
//!
//! `cargo run --release -p gait-tasks --example reachability -- [--samples N] [--rolls] [--settle S]`

use std::path::Path;

use gait_robot::{ControlledJoint, Joints, RobotModel};
use gait_sim::{SimConfig, World};
use gait_tasks::PoseTarget;

mod common;
use common::arg;

/// Distance from a point to a rectangle (0 inside), cm.
fn distance(t: &PoseTarget, [x, y]: [f64; 2]) -> f64 {
    let r = &t.region;
    let dx = (r.x_cm[0] - x).max(0.0).max(x - r.x_cm[1]);
    let dy = (r.y_cm[0] - y).max(0.0).max(y - r.y_cm[1]);
    dx.hypot(dy)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let samples: usize = arg(&args, "--samples", 300);
    let settle: f64 = arg(&args, "--settle", 1.5);
    let rolls = args.iter().any(|a| a == "--rolls");
    let toml = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml");
    let robot = RobotModel::load(toml).expect("robots/nao/nao.toml loads");
    let mut world = World::new(&robot, SimConfig::default()).expect("the world builds");
    let mut joints: Vec<ControlledJoint> = robot.controlled.clone();
    if rolls {
        let [l, r] = robot.legs;
        for joint in [l.hip_roll, r.hip_roll, l.ankle_roll, r.ankle_roll] {
            joints.push(ControlledJoint {
                joint,
                min: -10f64.to_radians(),
                max: 10f64.to_radians(),
            });
        }
    }
    let targets = PoseTarget::all_paper();
    let mut hits = [0usize; 12];
    let mut nearest = [f64::INFINITY; 12];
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
            world.set_targets_clamped(&start.map(|j, s| s + a * (goal[j] - s)));
            world.step_n(5).expect("stable");
        }
        world.run_for(settle).expect("stable");
        if world.ground_truth().fell {
            falls += 1;
            continue;
        }
        let s = world.sense();
        for (i, t) in targets.iter().enumerate() {
            let foot = if t.id <= 6 { 1 } else { 0 };
            if let Some([x, y]) = s.zmp[foot] {
                let d = distance(t, [x * 100.0, y * 100.0]);
                nearest[i] = nearest[i].min(d);
                hits[i] += usize::from(d == 0.0);
            }
        }
    }
    println!("samples {samples}, rolls {rolls}, settle {settle} s, falls {falls}");
    for (i, t) in targets.iter().enumerate() {
        println!(
            "pose {:2}: {:4} samples inside x {:?} y {:?}; nearest {:.2} cm away",
            t.id, hits[i], t.region.x_cm, t.region.y_cm, nearest[i]
        );
    }
}
