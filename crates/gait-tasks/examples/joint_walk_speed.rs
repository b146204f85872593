//! How fast does `NaoJointWalk-v2` step? Control steps per second on one thread,
//! with zero actions (the robot standing) and with small random actions, and what a
//! reset costs.
//!
//! `cargo run --release -p gait-tasks --example joint_walk_speed -- [STEPS]`
//! (2000 steps by default).

use std::path::Path;
use std::time::Instant;

use gait_env::Env;
use gait_robot::RobotModel;
use gait_sim::SimConfig;
use gait_tasks::{JointWalkConfig, JointWalkEnv};

fn main() {
    let steps: usize = std::env::args()
        .nth(1)
        .map_or(2000, |s| s.parse().expect("STEPS"));
    let robot =
        RobotModel::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml"))
            .expect("the NAO model");
    let built = Instant::now();
    let mut env = JointWalkEnv::new(&robot, SimConfig::default(), JointWalkConfig::default())
        .expect("the environment");
    println!("build: {:.1} ms", built.elapsed().as_secs_f64() * 1e3);
    let n = env.action_space().dim();
    for (name, amplitude) in [("zero actions", 0.0f32), ("random actions ±0.3", 0.3)] {
        env.reset(Some(1)).expect("reset");
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let (mut done, mut falls, mut total) = (0, 0, 0.0f64);
        let t = Instant::now();
        while done < steps {
            let action: Vec<f32> = (0..n)
                .map(|_| {
                    // xorshift: cheap, so that the loop times the environment.
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    amplitude * ((state >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0)
                })
                .collect();
            let s = env.step(action).expect("step");
            total += f64::from(s.reward.total());
            done += 1;
            if s.terminated || s.info.phase.is_nan() {
                falls += 1;
                env.reset(None).expect("reset");
            }
        }
        let secs = t.elapsed().as_secs_f64();
        println!(
            "{name}: {steps} steps in {secs:.2} s = {:.0} steps/s ({:.1}x real time), \
             {falls} falls, mean reward {:.3}",
            steps as f64 / secs,
            steps as f64 * env.config().control_dt_s / secs,
            total / steps as f64
        );
    }
    // Where the time goes: the physics of a control step, and one reading of the sensors.
    let mut world = gait_sim::World::new(&robot, SimConfig::default()).expect("a world");
    let per_control = (env.config().control_dt_s / world.config().timestep_s).round() as usize;
    let t = Instant::now();
    for _ in 0..steps {
        world.step_n(per_control).expect("physics");
    }
    let physics_us = t.elapsed().as_secs_f64() * 1e6 / steps as f64;
    let t = Instant::now();
    for _ in 0..steps {
        std::hint::black_box(world.sense());
    }
    let sense_us = t.elapsed().as_secs_f64() * 1e6 / steps as f64;
    println!(
        "per control step: physics {physics_us:.0} us ({per_control} steps), sense {sense_us:.0} us"
    );
    let t = Instant::now();
    for k in 0..100 {
        env.reset(Some(k)).expect("reset");
    }
    println!("reset: {:.3} ms", t.elapsed().as_secs_f64() * 10.0);
    // With a stiffness spread every episode compiles a world of its own.
    let mut config = JointWalkConfig::default();
    config.randomise.stiffness_spread_pct = 10.0;
    let mut env = JointWalkEnv::new(&robot, SimConfig::default(), config).expect("the environment");
    let t = Instant::now();
    for k in 0..20 {
        env.reset(Some(k)).expect("reset");
    }
    println!(
        "reset with a world rebuilt: {:.1} ms",
        t.elapsed().as_secs_f64() * 50.0
    );
}
