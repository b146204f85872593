//! Learning-quality benchmark: the DQN on CartPole-v1, several seeds.
//!
//! ```text
//! cargo run --release -p gait-learn --example cartpole -- --seeds 5 --json
//! ```
//!
//! Each seed trains for `--steps` environment steps (default 50 000). Every
//! `--eval-every` steps (default 2 500) the greedy policy plays 100 episodes
//! of a separate CartPole-v1 (reset seeds 1 000 000 + k, never used in
//! training); `steps_to_475` is the first of these evaluation points whose
//! mean return is at least 475 (null if none), `final_mean_return` the mean
//! of the 100 greedy episodes after the last step. Prints one JSON object per
//! seed. The configuration (RL Zoo's CartPole-v1 hyper-parameters on our
//! DQN) is `cartpole_config` below and in docs/dqn.md.

use std::time::Instant;

use clap::Parser;
use gait_env::classic::cartpole_v1;
use gait_learn::dqn::{Dqn, DqnConfig, EpsilonSchedule, Loss, TargetNetwork, TrainControl, train};
use gait_learn::nn::{Activation, Init, OptimizerConfig};
use rayon::prelude::*;
use serde_json::json;

#[derive(Parser)]
struct Args {
    /// Number of seeds (0, 1, ... n-1 plus --first-seed).
    #[arg(long, default_value_t = 5)]
    seeds: u64,
    /// The first seed.
    #[arg(long, default_value_t = 0)]
    first_seed: u64,
    /// Environment steps per seed.
    #[arg(long, default_value_t = 50_000)]
    steps: u64,
    /// Environment steps between greedy evaluations.
    #[arg(long, default_value_t = 2_500)]
    eval_every: u64,
    /// Greedy episodes per evaluation.
    #[arg(long, default_value_t = 100)]
    eval_episodes: u64,
    /// One JSON object per seed (otherwise a table).
    #[arg(long)]
    json: bool,
    /// Use Double DQN (van Hasselt et al. 2016) on top of RL Zoo's settings.
    #[arg(long)]
    double_dqn: bool,
}

/// RL Zoo's DQN hyper-parameters for CartPole-v1 (lr 2.3e-3, batch 64, buffer
/// 100 000, learning starts 1 000, gamma 0.99, target sync every 10 steps,
/// 128 updates every 256 steps, epsilon 1 -> 0.04 over the first 16 % of
/// 50 000 steps, [256, 256] ReLU), with SB3's Huber loss and gradient norm 10.
fn cartpole_config(total_steps: u64, double_dqn: bool) -> DqnConfig {
    let mut c = DqnConfig::tuned();
    c.gamma = 0.99;
    c.buffer_capacity = 100_000;
    c.batch_size = 64;
    c.learning_starts = 1_000;
    c.train_frequency = 256;
    c.gradient_steps = 128;
    c.target_network = Some(TargetNetwork {
        interval_steps: 10,
        tau: 1.0,
    });
    c.double_dqn = double_dqn;
    c.loss = Loss::Huber;
    c.max_grad_norm = Some(10.0);
    c.optimizer = OptimizerConfig::adam(2.3e-3);
    c.epsilon = EpsilonSchedule {
        start: 1.0,
        end: 0.04,
        decay_steps: 8_000,
    };
    c.q_network.hidden_units = vec![256, 256];
    c.q_network.hidden_activation = Activation::Relu;
    c.q_network.init = Init::TorchDefault;
    c.total_steps = total_steps;
    c.checkpoint_interval = 0;
    c
}

fn run_seed(seed: u64, args: &Args) -> serde_json::Value {
    let start = Instant::now();
    let mut env = cartpole_v1();
    let mut dqn =
        Dqn::new(cartpole_config(args.steps, args.double_dqn), seed, &env).expect("valid config");
    let mut steps_to_475 = None;
    let mut evaluations = Vec::new();
    let mut step = 0;
    while step < args.steps {
        step = (step + args.eval_every).min(args.steps);
        let control = TrainControl {
            until_step: Some(step),
            ..TrainControl::default()
        };
        train(&mut dqn, &mut env, &control).expect("CartPole never fails");
        let mean = dqn
            .policy()
            .evaluate(&mut cartpole_v1(), args.eval_episodes, 1_000_000)
            .expect("CartPole never fails");
        evaluations.push((step, mean));
        if steps_to_475.is_none() && mean >= 475.0 {
            steps_to_475 = Some(step);
        }
    }
    json!({
        "seed": seed,
        "steps_to_475": steps_to_475,
        "final_mean_return": evaluations.last().map(|e| e.1),
        "updates": dqn.counters().updates,
        "evaluations": evaluations,
        "seconds": start.elapsed().as_secs_f64(),
    })
}

fn main() {
    let args = Args::parse();
    let start = Instant::now();
    let seeds: Vec<u64> = (args.first_seed..args.first_seed + args.seeds).collect();
    // Independent runs in parallel, one per core.
    let results: Vec<_> = seeds
        .par_iter()
        .map(|&seed| run_seed(seed, &args))
        .collect();
    for r in &results {
        if args.json {
            println!("{r}");
        } else {
            println!(
                "seed {:>3}  steps_to_475 {:>6}  final_mean_return {:>6.1}  ({:.1} s)",
                r["seed"],
                r["steps_to_475"],
                r["final_mean_return"].as_f64().unwrap_or(f64::NAN),
                r["seconds"].as_f64().unwrap_or(0.0)
            );
        }
    }
    let solved = results
        .iter()
        .filter(|r| r["final_mean_return"].as_f64().is_some_and(|m| m >= 475.0))
        .count();
    eprintln!(
        "{solved}/{} seeds at >= 475 after {} steps; wall time {:.1} s",
        results.len(),
        args.steps,
        start.elapsed().as_secs_f64()
    );
}
