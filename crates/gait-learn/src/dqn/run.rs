//! A run directory end to end, and several independent runs in parallel.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use gait_env::{Discrete, Env};
use rayon::prelude::*;

use super::checkpoint::CHECKPOINT_FILE;
use super::{Dqn, DqnConfig, DqnError, Outcome, TrainControl, train};
use crate::store::write_atomic;

/// The merged configuration written into each run directory.
pub const CONFIG_FILE: &str = "config.toml";

/// Trains in `run_dir`: resumes from its checkpoint if there is one (refusing
/// a mismatched or corrupt one), else starts afresh; writes `config.toml`
/// (the `[dqn]` table, the seed and the crate version), `metrics.jsonl` and
/// `checkpoint.safetensors`.
///
/// A binary wires Ctrl-C to `stop` with the `ctrlc` crate:
///
/// ```text
/// let stop = Arc::new(AtomicBool::new(false));
/// let flag = Arc::clone(&stop);
/// ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst))?;
/// match gait_learn::dqn::run(&mut env, config, seed, &run_dir, Some(&stop))? {
///     (_, Outcome::Interrupted { steps, checkpoint }) => {
///         eprintln!("interrupted at step {steps}; checkpoint {checkpoint:?}; run again to resume");
///         std::process::exit(130);
///     }
///     (dqn, Outcome::Finished { .. }) => dqn.policy().save(&run_dir.join("policy.safetensors"))?,
/// }
/// ```
pub fn run<E: Env<Space = Discrete>>(
    env: &mut E,
    config: DqnConfig,
    seed: u64,
    run_dir: &Path,
    stop: Option<&AtomicBool>,
) -> Result<(Dqn, Outcome), DqnError> {
    let io = |file: PathBuf| move |source| DqnError::Io { file, source };
    std::fs::create_dir_all(run_dir).map_err(io(run_dir.into()))?;
    let checkpoint = run_dir.join(CHECKPOINT_FILE);
    let mut dqn = if checkpoint.exists() {
        Dqn::load_checkpoint(&checkpoint, config, seed, env)?
    } else {
        Dqn::new(config, seed, env)?
    };
    let header = format!(
        "# gait-learn {} DQN run\nseed = {seed}\nenv_id = {:?}\n\n",
        env!("CARGO_PKG_VERSION"),
        env.id().to_string()
    );
    let config_file = run_dir.join(CONFIG_FILE);
    let text = header + &dqn.config().to_toml();
    write_atomic(&config_file, text.as_bytes()).map_err(io(config_file.clone()))?;
    let control = TrainControl {
        until_step: None,
        run_dir: Some(run_dir),
        stop,
    };
    let outcome = train(&mut dqn, env, &control)?;
    Ok((dqn, outcome))
}

/// Trains one independent run per seed, in parallel across the rayon pool,
/// each with its own environment from `make_env(seed)` and, with `runs_root`,
/// its own run directory `runs_root/seed-{seed}`. Results come in seed order.
pub fn train_many<E, F>(
    make_env: F,
    config: &DqnConfig,
    seeds: &[u64],
    runs_root: Option<&Path>,
    stop: Option<&AtomicBool>,
) -> Vec<Result<(Dqn, Outcome), DqnError>>
where
    E: Env<Space = Discrete>,
    F: Fn(u64) -> E + Sync,
{
    seeds
        .par_iter()
        .map(|&seed| {
            let mut env = make_env(seed);
            match runs_root {
                Some(root) => run(
                    &mut env,
                    config.clone(),
                    seed,
                    &root.join(format!("seed-{seed}")),
                    stop,
                ),
                None => {
                    let mut dqn = Dqn::new(config.clone(), seed, &env)?;
                    let control = TrainControl {
                        stop,
                        ..TrainControl::default()
                    };
                    let outcome = train(&mut dqn, &mut env, &control)?;
                    Ok((dqn, outcome))
                }
            }
        })
        .collect()
}
