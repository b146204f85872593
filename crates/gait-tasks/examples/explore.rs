//! How often does random exploration meet the walk task's goal?
//!
//! Runs `--episodes` episodes (200 by default) of the walk task at each action time
//! with uniformly random poses of a library, as a DQN's epsilon-greedy exploration does
//! at epsilon 1, and counts, for each of the two ways of measuring the sonars'
//! distance ([`DistanceFrom`]: from the chest, the paper's reading, and from the
//! feet), how many episodes reached the goal and how far the distance got before the
//! episode ended. The task is the paper's (`WalkTaskConfig::default()`: 8 cm, falls and
//! deviations end an episode, 60 poses at most); falls are judged by ground truth. A
//! learner with the paper's sparse reward learns nothing toward the goal until some
//! episode reaches it.
//!
//! `cargo run --release -p gait-tasks --example explore -- LIBRARY [--episodes N] [--seed S]
//! [--max-steps N] [--from chest|feet]`
//!
//! `--max-steps` changes the episode's limit of poses (the paper's episodes end only at
//! the goal, a fall or a deviation); `--from` keeps one of the two measures.

use std::path::Path;

use gait_env::Env;
use gait_robot::RobotModel;
use gait_sim::{SimConfig, World};
use gait_tasks::{DistanceFrom, FallDetection, PoseLibrary, WalkEnv, WalkTaskConfig};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

mod common;
use common::arg;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(library) = args.get(1).filter(|a| !a.starts_with("--")) else {
        eprintln!(
            "usage: explore LIBRARY [--episodes N] [--seed S] [--max-steps N] [--from chest|feet]"
        );
        std::process::exit(2);
    };
    let episodes: usize = arg(&args, "--episodes", 200);
    let seed: u64 = arg(&args, "--seed", 0);
    let max_episode_steps: u32 = arg(
        &args,
        "--max-steps",
        WalkTaskConfig::default().max_episode_steps,
    );
    let from: String = arg(&args, "--from", "both".to_owned());
    let measures: Vec<DistanceFrom> = match from.as_str() {
        "chest" => vec![DistanceFrom::Chest],
        "feet" => vec![DistanceFrom::Feet],
        _ => vec![DistanceFrom::Chest, DistanceFrom::Feet],
    };
    let toml = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml");
    let robot = RobotModel::load(toml).expect("robots/nao/nao.toml loads");
    let lib = PoseLibrary::load(Path::new(library), &robot).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1);
    });
    println!(
        "random poses, {episodes} episodes of up to {max_episode_steps} poses an action time and measure (seed {seed})"
    );
    println!(
        "action time  measured from  goals  falls  deviations  farthest cm: median  90 %   max"
    );
    for action_time_s in [0.10, 0.15, 0.20, 0.25] {
        for &distance_from in &measures {
            let config = WalkTaskConfig {
                action_time_s,
                distance_from,
                max_episode_steps,
                ..WalkTaskConfig::default()
            };
            let world = World::new(&robot, SimConfig::default()).expect("the world builds");
            let mut env = WalkEnv::new(world, &lib, config, FallDetection::GroundTruth)
                .expect("the walk task builds");
            // The same action sequences for both measures.
            let mut rng = StdRng::seed_from_u64(seed);
            let (mut goals, mut falls, mut deviations) = (0, 0, 0);
            let mut farthest = Vec::with_capacity(episodes);
            for e in 0..episodes {
                env.reset(Some(seed.wrapping_add(e as u64))).expect("reset");
                let mut best = f64::NEG_INFINITY;
                loop {
                    let step = env
                        .step(rng.random_range(0..env.action_space().n()))
                        .expect("step");
                    best = best.max(step.info.distance_m);
                    if step.reward.term("goal").is_some_and(|g| g > 0.0) {
                        goals += 1;
                    }
                    if step.reward.term("fall").is_some_and(|f| f < 0.0) {
                        falls += 1;
                    } else if step.reward.term("deviation").is_some_and(|d| d < 0.0) {
                        deviations += 1;
                    }
                    if step.done() {
                        break;
                    }
                }
                farthest.push(best * 100.0);
            }
            farthest.sort_by(f64::total_cmp);
            let at = |q: f64| farthest[((farthest.len() - 1) as f64 * q).round() as usize];
            let from = match distance_from {
                DistanceFrom::Chest => "chest",
                DistanceFrom::Feet => "feet",
                DistanceFrom::Odometry => "odometry",
            };
            println!(
                "{action_time_s:9.2} s  {from:>13}  {goals:5}  {falls:5}  {deviations:10}  {:19.1}  {:5.1}  {:4.1}",
                at(0.5),
                at(0.9),
                at(1.0)
            );
        }
    }
}
