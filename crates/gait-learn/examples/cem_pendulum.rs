//! The cross-entropy method on Pendulum-v1: the mean greedy return over 10
//! episodes after each budget (a measure, not a test).
//!
//! `cargo run --release -p gait-learn --example cem_pendulum -- [STEPS] [HIDDEN] [POPULATION] [EPISODES]`
//! (`CEM_STD` and `CEM_ELITE` set the first spread and the elite share).

use std::sync::atomic::AtomicBool;

use gait_env::classic::pendulum_v1;
use gait_env::{Env, NoMask};
use gait_learn::Learner;
use gait_learn::cem::{Cem, CemConfig};

type PendulumEnv = gait_env::TimeLimit<gait_env::classic::Pendulum>;

fn main() {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("a number"))
        .collect();
    let steps = args.first().copied().unwrap_or(400_000);
    let hidden = args.get(1).copied().unwrap_or(16) as usize;
    let population = args.get(2).copied().unwrap_or(32) as usize;
    let episodes = args.get(3).copied().unwrap_or(1) as usize;
    let config = CemConfig {
        total_steps: steps,
        hidden: vec![hidden],
        population,
        episodes_per_candidate: episodes,
        initial_std: std::env::var("CEM_STD").map_or(0.5, |v| v.parse().unwrap()),
        elite_fraction: std::env::var("CEM_ELITE").map_or(0.2, |v| v.parse().unwrap()),
        ..CemConfig::default()
    };
    let mut envs = vec![pendulum_v1()];
    let mut cem = Cem::new(config, 1, &envs[0]).unwrap();
    let dir = tempfile_dir();
    let start = std::time::Instant::now();
    let stop = AtomicBool::new(false);
    for chunk in 1..=10 {
        let until = steps * chunk / 10;
        cem.train_until(&mut envs, until, &dir, Some(&stop))
            .unwrap();
        let mut policy = Learner::<PendulumEnv>::greedy_policy(&cem);
        let mut env = pendulum_v1();
        let mut total = 0.0;
        for k in 0..10 {
            let mut obs = env.reset(Some(1000 + k)).unwrap();
            loop {
                let s = env.step(policy.act(&obs, &NoMask)).unwrap();
                total += f64::from(s.reward.total());
                if s.done() {
                    break;
                }
                obs = s.observation;
            }
        }
        println!(
            "{:>8} steps  {:>6.1} s  mean return {:.1}",
            Learner::<PendulumEnv>::steps(&cem),
            start.elapsed().as_secs_f64(),
            total / 10.0
        );
    }
}

fn tempfile_dir() -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("cem-pendulum-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
