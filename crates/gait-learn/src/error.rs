//! Errors of the networks, files, configurations and learners.

use std::path::PathBuf;

use gait_env::EnvError;

use crate::dqn::DqnError;

/// An error of the network layer: configuration, weights files.
#[derive(Debug, thiserror::Error)]
pub enum NnError {
    /// An MLP configuration that cannot be built.
    #[error("invalid MLP configuration: {0}")]
    BadConfig(String),
    /// A parameter vector of the wrong length for its configuration.
    #[error("parameter vector has {found} values, the configuration needs {expected}")]
    ParamCount {
        /// What the configuration needs.
        expected: usize,
        /// What was given.
        found: usize,
    },
    /// A tensor file or its sidecar does not match what was expected.
    #[error("{}: {what}", file.display())]
    Mismatch {
        /// The offending file.
        file: PathBuf,
        /// What does not match (tensor name, expected and found shapes).
        what: String,
    },
    /// A file could not be read or written.
    #[error("cannot read or write {}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

/// Why a learner could not be opened, train, or save its policy: the error of
/// the [`crate::Learner`] contract, whatever the algorithm.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// Deep Q-learning failed.
    #[error(transparent)]
    Dqn(#[from] DqnError),
    /// A network or weights file failed.
    #[error(transparent)]
    Nn(#[from] NnError),
    /// The environment failed at a step of training.
    #[error("environment error at step {step}")]
    Env {
        /// The learner's step count.
        step: u64,
        /// The environment's error.
        source: EnvError,
    },
    /// A learner's configuration field is out of its range.
    #[error("{learner}.{field} = {value}: {expected}")]
    BadConfig {
        /// The learner (`cem`, `ppo`).
        learner: &'static str,
        /// The field.
        field: &'static str,
        /// Its value, as written.
        value: String,
        /// What it must be.
        expected: &'static str,
    },
    /// A checkpoint could not be read, or does not fit the run.
    #[error("checkpoint {}: {what}", file.display())]
    Checkpoint {
        /// The checkpoint file.
        file: PathBuf,
        /// What is wrong with it.
        what: String,
    },
    /// Training diverged (a non-finite loss or parameter).
    #[error("{learner} diverged at step {step}: {what}")]
    Diverged {
        /// The learner.
        learner: &'static str,
        /// The step count.
        step: u64,
        /// What became non-finite.
        what: String,
    },
    /// The learner does not learn this environment's action space.
    #[error("learner {learner} cannot learn {env}: its action space is {space}")]
    Unsupported {
        /// The learner's name.
        learner: &'static str,
        /// The environment's id.
        env: String,
        /// The kind of its action space.
        space: &'static str,
    },
}
