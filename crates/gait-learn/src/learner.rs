//! The two small traits a level runner drives: a [`Learner`] trains on an
//! environment and hands out a [`Policy`]. DQN implements both; a new algorithm
//! is one more implementation, named in a preset by its [`LearnerKind`].

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use gait_env::{ActionMask, Env};
use serde::{Deserialize, Serialize};

use crate::NnError;
use crate::dqn::{CHECKPOINT_FILE, Dqn, DqnConfig, DqnError, GreedyPolicy, Outcome, TrainControl};

/// The learning algorithms a preset can name (`learner = "dqn"`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LearnerKind {
    /// Deep Q-learning ([`Dqn`]): the paper's figure 15 or the tuned DQN, as its
    /// configuration says.
    #[default]
    Dqn,
}

/// How a call to [`Learner::train_until`] ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Trained {
    /// The step count was reached.
    Reached,
    /// The stop flag was set; the learner checkpointed into its run directory.
    Stopped {
        /// The checkpoint written, if any.
        checkpoint: Option<PathBuf>,
    },
}

/// A learning algorithm as a level runner sees it: it counts its environment
/// steps, trains on an environment until a step count (checkpointing in its run
/// directory so that a stopped run resumes bit for bit), and gives its greedy
/// policy for the checks between trainings.
pub trait Learner<E: Env> {
    /// Environment steps taken so far (those of a resumed checkpoint included).
    fn steps(&self) -> u64;
    /// Trains on `env` until `until_step` steps in total, or until `stop` is set.
    fn train_until(
        &mut self,
        env: &mut E,
        until_step: u64,
        run_dir: &Path,
        stop: Option<&AtomicBool>,
    ) -> Result<Trained, DqnError>;
    /// The policy that acts greedily on what has been learned so far.
    fn greedy_policy(&self) -> Box<dyn Policy>;
    /// The learner's configuration as TOML, for the run directory.
    fn config_toml(&self) -> String;
}

/// A policy: an action for an observation among the actions a mask allows.
pub trait Policy: Send {
    /// The action for `observation`.
    fn act(&mut self, observation: &[f32], mask: &ActionMask) -> usize;
    /// Saves the policy (its network as safetensors with a config sidecar).
    fn save(&self, path: &Path) -> Result<(), NnError>;
}

impl Policy for GreedyPolicy {
    fn act(&mut self, observation: &[f32], mask: &ActionMask) -> usize {
        GreedyPolicy::act(self, observation, mask)
    }

    fn save(&self, path: &Path) -> Result<(), NnError> {
        GreedyPolicy::save(self, path)
    }
}

impl<E: Env> Learner<E> for Dqn {
    fn steps(&self) -> u64 {
        self.counters().steps
    }

    fn train_until(
        &mut self,
        env: &mut E,
        until_step: u64,
        run_dir: &Path,
        stop: Option<&AtomicBool>,
    ) -> Result<Trained, DqnError> {
        let control = TrainControl {
            until_step: Some(until_step),
            run_dir: Some(run_dir),
            stop,
        };
        Ok(match crate::dqn::train(self, env, &control)? {
            Outcome::Finished { .. } => Trained::Reached,
            Outcome::Interrupted { checkpoint, .. } => Trained::Stopped { checkpoint },
        })
    }

    fn greedy_policy(&self) -> Box<dyn Policy> {
        Box::new(self.policy())
    }

    fn config_toml(&self) -> String {
        self.config().to_toml()
    }
}

/// Opens the learner `kind` in `run_dir` for `env`: resumed from its checkpoint
/// there if there is one (refused if it does not match), else a fresh one.
pub fn open_learner<E: Env + 'static>(
    kind: LearnerKind,
    config: DqnConfig,
    seed: u64,
    env: &E,
    run_dir: &Path,
) -> Result<Box<dyn Learner<E>>, DqnError> {
    match kind {
        LearnerKind::Dqn => {
            let checkpoint = run_dir.join(CHECKPOINT_FILE);
            let dqn = if checkpoint.exists() {
                Dqn::load_checkpoint(&checkpoint, config, seed, env)?
            } else {
                Dqn::new(config, seed, env)?
            };
            Ok(Box::new(dqn))
        }
    }
}
