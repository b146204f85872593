//! The two small traits a level runner drives: a [`Learner`] trains on an
//! environment and hands out a [`Policy`] that acts in the environment's action
//! space. A preset names the learner and gives its table ([`LearnerConfig`]);
//! [`open_learner`] builds the one that fits the environment's action space
//! ([`OpenLearner`]): DQN for a discrete space, the cross-entropy method for a
//! box. A new algorithm is one module, one variant of [`LearnerConfig`] and
//! one arm of the [`OpenLearner`] of the spaces it learns.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use gait_env::{ActionMask, ActionSpace, BoxSpace, Discrete, Env};
use serde::{Deserialize, Serialize};

use crate::cem::{CEM_CHECKPOINT_FILE, Cem, CemConfig};
use crate::dqn::{CHECKPOINT_FILE, Dqn, DqnConfig, GreedyPolicy, Outcome, TrainControl};
use crate::ppo::{PPO_CHECKPOINT_FILE, Ppo, PpoConfig};
use crate::{BoxPolicy, LearnError};

/// The learning algorithms a preset can name (`learner = "dqn"`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LearnerKind {
    /// Deep Q-learning ([`Dqn`]): the paper's figure 15 or the tuned DQN, as its
    /// configuration says. Discrete actions.
    #[default]
    Dqn,
    /// The cross-entropy method ([`Cem`]) over a deterministic network: box
    /// actions; a reference learner for the continuous contract.
    Cem,
    /// Proximal policy optimisation ([`Ppo`]) with a Gaussian policy: box
    /// actions.
    Ppo,
}

impl LearnerKind {
    /// The name a preset writes.
    pub fn name(self) -> &'static str {
        match self {
            Self::Dqn => "dqn",
            Self::Cem => "cem",
            Self::Ppo => "ppo",
        }
    }
}

/// A learner with its configuration: what a level plan carries, so that a
/// level never names a learner's configuration type.
#[derive(Debug, Clone, PartialEq)]
pub enum LearnerConfig {
    /// Deep Q-learning.
    Dqn(DqnConfig),
    /// The cross-entropy method.
    Cem(CemConfig),
    /// Proximal policy optimisation.
    Ppo(PpoConfig),
}

impl LearnerConfig {
    /// Which learner this is.
    pub fn kind(&self) -> LearnerKind {
        match self {
            Self::Dqn(_) => LearnerKind::Dqn,
            Self::Cem(_) => LearnerKind::Cem,
            Self::Ppo(_) => LearnerKind::Ppo,
        }
    }

    /// The budget of the whole run (environment steps).
    pub fn total_steps(&self) -> u64 {
        match self {
            Self::Dqn(c) => c.total_steps,
            Self::Cem(c) => c.total_steps,
            Self::Ppo(c) => c.total_steps,
        }
    }

    /// Checks the configuration's every field, naming the first out of its range.
    pub fn validate(&self) -> Result<(), LearnError> {
        match self {
            Self::Dqn(c) => Ok(c.validate()?),
            Self::Cem(c) => c.validate(),
            Self::Ppo(c) => c.validate(),
        }
    }

    /// The same learner with another budget (environment steps).
    pub fn with_total_steps(&self, total_steps: u64) -> Self {
        match self {
            Self::Dqn(c) => Self::Dqn(DqnConfig {
                total_steps,
                ..c.clone()
            }),
            Self::Cem(c) => Self::Cem(CemConfig {
                total_steps,
                ..c.clone()
            }),
            Self::Ppo(c) => Self::Ppo(PpoConfig {
                total_steps,
                ..c.clone()
            }),
        }
    }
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
/// directory so that a stopped run resumes bit for bit), and gives the policy
/// it has learned for the checks between trainings.
pub trait Learner<E: Env> {
    /// Environment steps taken so far (those of a resumed checkpoint included).
    fn steps(&self) -> u64;
    /// How many training environments it steps side by side (the runner
    /// builds that many and passes them to every [`Learner::train_until`]).
    fn parallel_envs(&self) -> usize {
        1
    }
    /// Trains on `envs` (as many as [`Learner::parallel_envs`], the same ones
    /// from call to call within a process) until at least `until_step` steps
    /// in total (a learner that collects in whole batches may pass it by less
    /// than a batch), or until `stop` is set.
    fn train_until(
        &mut self,
        envs: &mut [E],
        until_step: u64,
        run_dir: &Path,
        stop: Option<&AtomicBool>,
    ) -> Result<Trained, LearnError>;
    /// The policy that acts on what has been learned so far, without
    /// exploration (DQN's greedy action, a Gaussian policy's mean).
    fn greedy_policy(&self) -> Box<dyn Policy<E::Space>>;
    /// The learner's configuration as TOML, for the run directory.
    fn config_toml(&self) -> String;
}

/// A policy: an action of space `S` for an observation, among the actions
/// the state's mask allows. `Policy` alone is a discrete policy.
pub trait Policy<S: ActionSpace = Discrete>: Send {
    /// The action for `observation`.
    fn act(&mut self, observation: &[f32], mask: &S::Mask) -> S::Action;
    /// Saves the policy (its network as safetensors with what it needs to act).
    fn save(&self, path: &Path) -> Result<(), LearnError>;
}

impl Policy for GreedyPolicy {
    fn act(&mut self, observation: &[f32], mask: &ActionMask) -> usize {
        GreedyPolicy::act(self, observation, mask)
    }

    fn save(&self, path: &Path) -> Result<(), LearnError> {
        Ok(GreedyPolicy::save(self, path)?)
    }
}

impl Policy<BoxSpace> for BoxPolicy {
    fn act(&mut self, observation: &[f32], _: &gait_env::NoMask) -> Vec<f32> {
        BoxPolicy::act(self, observation)
    }

    fn save(&self, path: &Path) -> Result<(), LearnError> {
        Ok(BoxPolicy::save(self, path)?)
    }
}

impl<E: Env<Space = Discrete>> Learner<E> for Dqn {
    fn steps(&self) -> u64 {
        self.counters().steps
    }

    fn train_until(
        &mut self,
        envs: &mut [E],
        until_step: u64,
        run_dir: &Path,
        stop: Option<&AtomicBool>,
    ) -> Result<Trained, LearnError> {
        let env = &mut envs[0];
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

/// The learners an action space can be learned by: [`open_learner`] asks the
/// environment's space, so that a discrete level never meets a box learner.
pub trait OpenLearner: ActionSpace + Sized {
    /// Opens the learner `config` names for `env` (see [`open_learner`]).
    fn open<E: Env<Space = Self> + Send + 'static>(
        config: &LearnerConfig,
        seed: u64,
        env: &E,
        run_dir: &Path,
    ) -> Result<Box<dyn Learner<E>>, LearnError>;
}

impl OpenLearner for Discrete {
    fn open<E: Env<Space = Self> + Send + 'static>(
        config: &LearnerConfig,
        seed: u64,
        env: &E,
        run_dir: &Path,
    ) -> Result<Box<dyn Learner<E>>, LearnError> {
        match config {
            LearnerConfig::Dqn(config) => {
                let checkpoint = run_dir.join(CHECKPOINT_FILE);
                let dqn = if checkpoint.exists() {
                    Dqn::load_checkpoint(&checkpoint, config.clone(), seed, env)?
                } else {
                    Dqn::new(config.clone(), seed, env)?
                };
                Ok(Box::new(dqn))
            }
            other => Err(LearnError::Unsupported {
                learner: other.kind().name(),
                env: env.id().to_string(),
                space: "discrete",
            }),
        }
    }
}

impl OpenLearner for BoxSpace {
    fn open<E: Env<Space = Self> + Send + 'static>(
        config: &LearnerConfig,
        seed: u64,
        env: &E,
        run_dir: &Path,
    ) -> Result<Box<dyn Learner<E>>, LearnError> {
        match config {
            LearnerConfig::Cem(config) => {
                let checkpoint = run_dir.join(CEM_CHECKPOINT_FILE);
                let cem = if checkpoint.exists() {
                    Cem::load_checkpoint(&checkpoint, config.clone(), seed, env)?
                } else {
                    Cem::new(config.clone(), seed, env)?
                };
                Ok(Box::new(cem))
            }
            LearnerConfig::Ppo(config) => {
                let checkpoint = run_dir.join(PPO_CHECKPOINT_FILE);
                let ppo = if checkpoint.exists() {
                    Ppo::load_checkpoint(&checkpoint, config.clone(), seed, env)?
                } else {
                    let mut ppo = Ppo::new(config.clone(), seed, env)?;
                    ppo.warm_start()?;
                    ppo
                };
                Ok(Box::new(ppo))
            }
            other => Err(LearnError::Unsupported {
                learner: other.kind().name(),
                env: env.id().to_string(),
                space: "box",
            }),
        }
    }
}

/// Opens the learner `config` names in `run_dir` for `env`: resumed from its
/// checkpoint there if there is one (refused if it does not match), else a
/// fresh one; refused when the learner cannot learn the environment's action
/// space.
pub fn open_learner<E>(
    config: &LearnerConfig,
    seed: u64,
    env: &E,
    run_dir: &Path,
) -> Result<Box<dyn Learner<E>>, LearnError>
where
    E: Env + Send + 'static,
    E::Space: OpenLearner,
{
    E::Space::open(config, seed, env, run_dir)
}
