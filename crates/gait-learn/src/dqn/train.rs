//! The DQN loop, top to bottom in one function (after CleanRL's `dqn.py`).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use gait_env::{Discrete, Env};
use serde_json::json;

use super::agent::{Dqn, Episode};
use super::checkpoint::CHECKPOINT_FILE;
use super::metrics::{Metrics, MetricsSeen, episode_line};
use super::replay::Transition;
use super::{DqnError, ResumeMismatch};
use crate::derive_seed_indexed;

/// How far to run and where to write.
#[derive(Debug, Clone, Copy, Default)]
pub struct TrainControl<'a> {
    /// Stop after this many environment steps in total (counting steps of
    /// earlier calls and resumed runs); `None` = the config's `total_steps`.
    pub until_step: Option<u64>,
    /// The run directory for `metrics.jsonl` and `checkpoint.safetensors`;
    /// `None` writes nothing.
    pub run_dir: Option<&'a Path>,
    /// Set by a signal handler (Ctrl-C): the loop checkpoints and returns
    /// [`Outcome::Interrupted`] before its next step.
    pub stop: Option<&'a AtomicBool>,
}

/// How a call to [`train`] ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// The step budget was reached.
    Finished {
        /// Environment steps taken in total.
        steps: u64,
    },
    /// The stop flag was set; the state was checkpointed if there is a run
    /// directory.
    Interrupted {
        /// Environment steps taken in total.
        steps: u64,
        /// The checkpoint written, if any.
        checkpoint: Option<PathBuf>,
    },
}

/// Runs the DQN on `env` until `control`'s step budget (or the stop flag).
///
/// Call it again with a larger budget to continue (the agent keeps the
/// episode in progress; pass the same `env`). After [`Dqn::load_checkpoint`]
/// the environment is rebuilt by a seeded reset and a replay of the episode's
/// actions, which [`gait_env::check_env`] guarantees to be deterministic.
pub fn train<E: Env<Space = Discrete>>(
    dqn: &mut Dqn,
    env: &mut E,
    control: &TrainControl<'_>,
) -> Result<Outcome, DqnError> {
    let until = control.until_step.unwrap_or(dqn.config.total_steps);
    let mut metrics = match control.run_dir {
        Some(dir) => Some(Metrics::open(dir, dqn.metrics_seen)?),
        None => None,
    };
    sync_env(dqn, env)?;
    let (mut clock, mut clock_step) = (Instant::now(), dqn.counters.steps);

    while dqn.counters.steps < until {
        if control.stop.is_some_and(|s| s.load(Ordering::SeqCst)) {
            let checkpoint = save(dqn, control.run_dir, metrics.as_mut())?;
            return Ok(Outcome::Interrupted {
                steps: dqn.counters.steps,
                checkpoint,
            });
        }
        let step = dqn.counters.steps;

        // 1. Act epsilon-greedily among the allowed actions.
        let mask = env.action_mask();
        let observation = std::mem::take(&mut dqn.episode.observation);
        let action = dqn.act(&observation, &mask);

        // 2. Step the environment. An error stops the run before anything of
        //    this step reaches the replay memory.
        let result = env
            .step(action)
            .map_err(|source| DqnError::Env { step, source })?;
        let next_mask = env.action_mask();

        // 3. Store the transition. Only `terminated` cuts the bootstrap: a
        //    truncated step keeps its real next observation and its value.
        dqn.replay.push(&Transition {
            observation: &observation,
            action,
            reward: result.reward.total(),
            next_observation: &result.observation,
            terminated: result.terminated,
            next_mask: next_mask.as_slice(),
        });
        dqn.counters.steps += 1;
        let steps = dqn.counters.steps;

        // 4. Episode bookkeeping: return, per-term sums, and the actions that
        //    let a resumed run rebuild this episode.
        let episode = &mut dqn.episode;
        episode.actions.push(action as u32);
        episode.return_ += f64::from(result.reward.total());
        for term in result.reward.terms() {
            match episode.terms.iter_mut().find(|(name, _)| name == term.name) {
                Some((_, sum)) => *sum += f64::from(term.value),
                None => episode
                    .terms
                    .push((term.name.to_string(), f64::from(term.value))),
            }
        }
        episode.observation = result.observation;
        if result.terminated || result.truncated {
            if let Some(m) = metrics.as_mut() {
                let e = &dqn.episode;
                let index = dqn.counters.episodes;
                m.line(&episode_line(
                    steps,
                    index,
                    e.return_,
                    e.actions.len(),
                    &e.terms,
                ))?;
            }
            dqn.counters.episodes += 1;
            start_episode(dqn, env)?;
        }

        // 5. Train: `gradient_steps` updates every `train_frequency` steps
        //    once `learning_starts` steps are in memory (the paper: one update
        //    a step once the 60-slot buffer is full).
        if steps >= dqn.config.learning_starts && steps.is_multiple_of(dqn.config.train_frequency) {
            for _ in 0..dqn.config.gradient_steps {
                let started = Instant::now();
                let (loss, mean_q) = dqn.update()?;
                dqn.window.update_seconds += started.elapsed().as_secs_f64();
                dqn.window.timed_updates += 1;
                dqn.window.loss_sum += f64::from(loss);
                dqn.window.q_sum += f64::from(mean_q);
                dqn.window.updates += 1;
            }
        }

        // 6. Sync the target network every `interval_steps` once training runs.
        if let Some(target) = dqn.config.target_network
            && steps >= dqn.config.learning_starts
            && steps.is_multiple_of(target.interval_steps)
        {
            dqn.sync_target();
        }

        // 7. Training metrics.
        if steps.is_multiple_of(dqn.config.log_interval)
            && let Some(m) = metrics.as_mut()
        {
            let w = std::mem::take(&mut dqn.window);
            let per_update = |sum: f64| (w.updates > 0).then(|| sum / w.updates as f64);
            let seconds = clock.elapsed().as_secs_f64().max(1e-9);
            m.line(&json!({
                "kind": "train",
                "step": steps,
                "updates": dqn.counters.updates,
                "target_syncs": dqn.counters.target_syncs,
                "loss": per_update(w.loss_sum),
                "mean_q": per_update(w.q_sum),
                "epsilon": dqn.epsilon(),
                "steps_per_second": (steps - clock_step) as f64 / seconds,
                // Wall time of one network update (the paper's figures 10-11), microseconds.
                "update_us": (w.timed_updates > 0)
                    .then(|| 1e6 * w.update_seconds / w.timed_updates as f64),
            }))?;
            (clock, clock_step) = (Instant::now(), steps);
        }

        // 8. Periodic checkpoint.
        let interval = dqn.config.checkpoint_interval;
        if interval > 0 && steps.is_multiple_of(interval) {
            save(dqn, control.run_dir, metrics.as_mut())?;
        }
    }
    save(dqn, control.run_dir, metrics.as_mut())?;
    Ok(Outcome::Finished {
        steps: dqn.counters.steps,
    })
}

/// Starts the next episode with its derived reset seed.
fn start_episode<E: Env<Space = Discrete>>(dqn: &mut Dqn, env: &mut E) -> Result<(), DqnError> {
    let seed = derive_seed_indexed(dqn.seed, "env", dqn.counters.episodes);
    let observation = env.reset(Some(seed)).map_err(|source| DqnError::Env {
        step: dqn.counters.steps,
        source,
    })?;
    dqn.episode = Episode {
        started: true,
        seed,
        observation,
        ..Episode::default()
    };
    dqn.env_in_sync = true;
    Ok(())
}

/// Brings `env` into the agent's episode state: a first reset, or after a
/// resume a seeded reset and a replay of the episode's actions.
fn sync_env<E: Env<Space = Discrete>>(dqn: &mut Dqn, env: &mut E) -> Result<(), DqnError> {
    if dqn.env_in_sync {
        return Ok(());
    }
    if !dqn.episode.started {
        return start_episode(dqn, env);
    }
    let step = dqn.counters.steps;
    let env_err = |source| DqnError::Env { step, source };
    let mut observation = env.reset(Some(dqn.episode.seed)).map_err(env_err)?;
    for &action in &dqn.episode.actions {
        observation = env.step(action as usize).map_err(env_err)?.observation;
    }
    let bits = |o: &[f32]| o.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    if bits(&observation) != bits(&dqn.episode.observation) {
        let what = format!(
            "replaying the episode's {} actions in {} gave {observation:?}, the checkpoint has {:?}",
            dqn.episode.actions.len(),
            env.id(),
            dqn.episode.observation
        );
        return Err(ResumeMismatch { step, what }.into());
    }
    dqn.env_in_sync = true;
    Ok(())
}

/// Writes the checkpoint into the run directory, if there is one.
fn save(
    dqn: &mut Dqn,
    run_dir: Option<&Path>,
    metrics: Option<&mut Metrics>,
) -> Result<Option<PathBuf>, DqnError> {
    let (Some(dir), Some(metrics)) = (run_dir, metrics) else {
        return Ok(None);
    };
    dqn.metrics_seen = MetricsSeen::Lines(metrics.flush()?);
    let path = dir.join(CHECKPOINT_FILE);
    dqn.save_checkpoint(&path)?;
    Ok(Some(path))
}
