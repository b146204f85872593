//! The one error type of the runs: [`RunError`], with the offending values in its
//! fields, and [`ResultExt`] to say what was being done when a lower error happened.
//!
//! The errors of the lower crates (the simulator, the tasks, the learner, the walking
//! engine) are wrapped transparently: their message and their causes stay their own.
//! A [`RunError::Context`] puts a line of context before its cause, and the cause is
//! the error's [`source`](std::error::Error::source): the binary's alternate display
//! of an error chain (or [`RunError::chain`]) prints `context: cause: cause of the
//! cause`.

use std::error::Error as StdError;
use std::fmt;
use std::path::{Path, PathBuf};

use gait_env::EnvError;
use gait_learn::NnError;
use gait_learn::dqn::DqnError;
use gait_robot::RobotError;
use gait_sim::SimError;
use gait_tasks::{LibraryError, TaskError};
use gait_walk::WalkError;

/// The result of a run's functions.
pub type Result<T, E = RunError> = std::result::Result<T, E>;

/// Why a run (or one of its parts) could not start, go on or finish.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// A file or directory could not be read, written, created or listed.
    #[error("{what} {}", path.display())]
    Io {
        /// What was being done, as the message opens (`reading`, `creating`,
        /// `reading preset`, `listing the walkers in`).
        what: &'static str,
        /// The file or directory.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A file or directory could not be renamed (the last step of an atomic write,
    /// or the archiving of an attempt).
    #[error("renaming {} to {}", from.display(), to.display())]
    Rename {
        /// The old name.
        from: PathBuf,
        /// The new name.
        to: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A file's content is invalid (JSON, TOML, CSV).
    #[error("{what} {}: {message}", path.display())]
    Parse {
        /// What the file is, or what was being done with it, as the message opens
        /// (`reading`, `invalid walker file`, `invalid JSON in`).
        what: &'static str,
        /// The file.
        path: PathBuf,
        /// What is wrong, in the parser's words (it names the line and the field).
        message: String,
    },
    /// A setting (a field of a preset or of a trial configuration) breaks its rule.
    #[error("{field} = {value}: {rule}")]
    Invalid {
        /// The field, dotted for nested ones (`fall.threshold`).
        field: String,
        /// Its value as given.
        value: String,
        /// The rule it breaks (`must be in (0, 1)`).
        rule: String,
    },
    /// A command-line flag or argument is refused.
    #[error("{arg} {value}: {rule}")]
    Argument {
        /// The flag or argument (`--hold`, `--pose`, `gait`, `action time`).
        arg: String,
        /// Its value as given (quoted where it is text).
        value: String,
        /// Why it is refused.
        rule: String,
    },
    /// A preset named by name or path does not exist.
    #[error(
        "preset {name:?} not found (looked for {}); shipped presets: {shipped}",
        path.display()
    )]
    PresetNotFound {
        /// The name or path given.
        name: String,
        /// The file looked for.
        path: PathBuf,
        /// The presets of the data folder, comma separated, sorted.
        shipped: String,
    },
    /// A baseline mode that is not one of the engine's presets.
    #[error("unknown baseline mode {mode:?}: the modes are normal, fast")]
    UnknownMode {
        /// The mode given.
        mode: String,
    },
    /// A run directory holds a run of another configuration; nothing was touched.
    #[error(
        "{} holds a run with another configuration ({why}); give another --out or remove it",
        dir.display()
    )]
    RunDir {
        /// The run directory.
        dir: PathBuf,
        /// What differs (`[dqn] differs: total_steps`, `seed differs`).
        why: String,
    },
    /// A non-empty directory that gaitlab did not create; nothing was touched.
    #[error(
        "{} is not a gaitlab run directory: it holds {first:?} (and maybe more) but no config.toml; give another --out, or an empty one",
        dir.display()
    )]
    ForeignDir {
        /// The directory.
        dir: PathBuf,
        /// One of the entries found in it.
        first: String,
    },
    /// A directory given as a `reproduce` run that holds none of its summaries;
    /// nothing was touched.
    #[error(
        "{} is not a `gaitlab reproduce` run directory: it holds none of {sections}",
        dir.display()
    )]
    NotAReproduceRun {
        /// The directory.
        dir: PathBuf,
        /// The summaries looked for, comma separated.
        sections: String,
    },
    /// Another process holds the run directory.
    #[error(
        "run directory {} is in use by another gaitlab process (pid {holder}); wait for it to end or give another --out",
        dir.display()
    )]
    Locked {
        /// The run directory.
        dir: PathBuf,
        /// The holder's process id, as its lock file says.
        holder: String,
    },
    /// A level run was stopped (Ctrl-C) while learning; its learner checkpointed.
    #[error(
        "interrupted at step {steps}; checkpoint {}; run the same command to resume",
        checkpoint.as_ref().map_or("(none)".into(), |p| p.display().to_string())
    )]
    Interrupted {
        /// The learner's environment steps when it stopped.
        steps: u64,
        /// The checkpoint written, if any.
        checkpoint: Option<PathBuf>,
    },
    /// A reproduction was stopped (Ctrl-C) between two of its steps.
    #[error("interrupted; run the same command again to resume")]
    InterruptedBetweenSteps,
    /// A pose library offers level 2 no pose: level 1 found none of them.
    #[error(
        "{}: no pose of the library was found by level 1; learn the poses again, or \
         set walk_learning.use_unfound_poses = true in the preset",
        library.display()
    )]
    NoFoundPoses {
        /// The pose library.
        library: PathBuf,
    },
    /// A walker's network and its pose library do not fit together.
    #[error(
        "walker {}: the network has {outputs} outputs but the library {poses} poses",
        dir.display()
    )]
    WalkerMismatch {
        /// The walker's directory.
        dir: PathBuf,
        /// Outputs of its Q-network.
        outputs: usize,
        /// Poses of its library.
        poses: usize,
    },
    /// A walker's network reads another number of values than its settings observe
    /// (its `walker_run.json` changed since it was learned).
    #[error(
        "walker {}: the network reads {inputs} values but its task observes {observed} (walker_run.json's task is not the one it learned with)",
        dir.display()
    )]
    WalkerInputs {
        /// The walker's directory.
        dir: PathBuf,
        /// Inputs of its Q-network.
        inputs: usize,
        /// Values its task's observation holds.
        observed: usize,
    },
    /// The fall module's data collection gave fewer balanced samples than asked for.
    #[error(
        "fall data: only {samples} balanced samples from {episodes} episodes \
         (fall.min_samples = {min_samples}); raise fall.episodes"
    )]
    TooFewSamples {
        /// Balanced samples collected.
        samples: usize,
        /// Collection episodes (`fall.episodes`).
        episodes: usize,
        /// Fewest balanced samples asked for (`fall.min_samples`).
        min_samples: usize,
    },
    /// Every sample of the fall data is held out for the test: nothing to train on.
    #[error("no training samples: collect more episodes (all {samples} samples are held out)")]
    NoTrainingSamples {
        /// The balanced samples, all held out.
        samples: usize,
    },
    /// A chart could not be drawn.
    #[error("drawing {}: {message}", path.display())]
    Draw {
        /// The SVG file.
        path: PathBuf,
        /// The plotting library's message.
        message: String,
    },
    /// A picture could not be encoded.
    #[error("{what} of {}", path.display())]
    Encode {
        /// What was being encoded (`PNG header`, `PNG data`).
        what: &'static str,
        /// The picture's file.
        path: PathBuf,
        /// The encoder's error.
        source: png::EncodingError,
    },
    /// A broken invariant of gaitlab itself (a bug, or a run directory edited by
    /// hand).
    #[error("{what}")]
    Internal {
        /// What should have held.
        what: &'static str,
    },
    /// A line of context before its cause: what was being done (`pose 3`, `trial 2
    /// of baseline:normal`). Its message is the context alone; the cause follows in
    /// the error's [`source`](std::error::Error::source) chain.
    #[error("{context}")]
    Context {
        /// What was being done.
        context: String,
        /// What went wrong.
        source: Box<RunError>,
    },
    /// The physics world failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A task refused its settings or a pose.
    #[error(transparent)]
    Task(#[from] TaskError),
    /// A pose library could not be read or written.
    #[error(transparent)]
    Library(#[from] LibraryError),
    /// An environment could not reset or step.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// The DQN could not start, continue or save.
    #[error(transparent)]
    Dqn(#[from] DqnError),
    /// A network or its weights file failed.
    #[error(transparent)]
    Nn(#[from] NnError),
    /// A learner other than the DQN could not start, continue or save.
    #[error(transparent)]
    Learn(gait_learn::LearnError),
    /// A robot description could not be loaded.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// The walking engine refused its settings or a command.
    #[error(transparent)]
    Walk(#[from] WalkError),
    /// A value could not be written or read as JSON.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// TOML text that does not parse into what it should (it names the line and the
    /// field).
    #[error(transparent)]
    TomlDe(#[from] toml::de::Error),
    /// A value that cannot be written as TOML.
    #[error(transparent)]
    TomlSer(#[from] toml::ser::Error),
    /// Text could not be formatted (writing a report into a string).
    #[error(transparent)]
    Fmt(#[from] fmt::Error),
}

impl RunError {
    /// A task's refusal of a setting as the runs' [`RunError::Invalid`] (a preset
    /// table's fields read alike whichever crate checks them); any other as it is.
    pub fn from_field(e: TaskError) -> RunError {
        match e {
            TaskError::InvalidField { field, value, rule } => {
                RunError::Invalid { field, value, rule }
            }
            e => RunError::Task(e),
        }
    }

    /// A [`RunError::Invalid`] setting.
    pub fn invalid(
        field: impl Into<String>,
        value: impl ToString,
        rule: impl Into<String>,
    ) -> RunError {
        RunError::Invalid {
            field: field.into(),
            value: value.to_string(),
            rule: rule.into(),
        }
    }

    /// A refused [`RunError::Argument`].
    pub fn argument(
        arg: impl Into<String>,
        value: impl ToString,
        rule: impl Into<String>,
    ) -> RunError {
        RunError::Argument {
            arg: arg.into(),
            value: value.to_string(),
            rule: rule.into(),
        }
    }

    /// This error with `context` before it (see [`RunError::Context`]).
    pub fn context(self, context: impl Into<String>) -> RunError {
        RunError::Context {
            context: context.into(),
            source: Box::new(self),
        }
    }

    /// The message and every cause, joined by `: ` (what the binary prints of an
    /// error).
    pub fn chain(&self) -> Chain<'_> {
        Chain(self)
    }
}

/// An error and its causes, displayed on one line joined by `: ` ([`RunError::chain`]).
#[derive(Debug, Clone, Copy)]
pub struct Chain<'a>(&'a (dyn StdError + 'static));

impl fmt::Display for Chain<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)?;
        let mut cause = self.0.source();
        while let Some(c) = cause {
            write!(f, ": {c}")?;
            cause = c.source();
        }
        Ok(())
    }
}

/// Context for the errors of a `Result`: the error becomes the cause of a
/// [`RunError::Context`].
pub trait ResultExt<T> {
    /// Puts `context` before the error.
    fn context(self, context: impl Into<String>) -> Result<T>;
    /// Puts the context `f` makes (only on an error) before the error.
    fn with_context<C: Into<String>>(self, f: impl FnOnce() -> C) -> Result<T>;
}

impl<T, E: Into<RunError>> ResultExt<T> for std::result::Result<T, E> {
    fn context(self, context: impl Into<String>) -> Result<T> {
        self.map_err(|e| e.into().context(context))
    }

    fn with_context<C: Into<String>>(self, f: impl FnOnce() -> C) -> Result<T> {
        self.map_err(|e| e.into().context(f()))
    }
}

/// A [`RunError::Io`] maker for `map_err`: `what` was being done to `path`.
pub(crate) fn io(what: &'static str, path: &Path) -> impl FnOnce(std::io::Error) -> RunError {
    move |source| RunError::Io {
        what,
        path: path.to_owned(),
        source,
    }
}

/// A [`RunError::Parse`] maker for `map_err`: the content of `path` is invalid.
pub(crate) fn parse<E: fmt::Display>(
    what: &'static str,
    path: &Path,
) -> impl FnOnce(E) -> RunError {
    move |e| RunError::Parse {
        what,
        path: path.to_owned(),
        message: e.to_string(),
    }
}

impl From<gait_learn::LearnError> for RunError {
    /// The DQN's and the networks' errors keep their own variants (and
    /// messages); the other learners' come as [`RunError::Learn`].
    fn from(error: gait_learn::LearnError) -> Self {
        match error {
            gait_learn::LearnError::Dqn(e) => RunError::Dqn(e),
            gait_learn::LearnError::Nn(e) => RunError::Nn(e),
            other => RunError::Learn(other),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn context_reads_as_a_chain_of_causes() {
        let cause = RunError::Io {
            what: "reading",
            path: "/x/result.json".into(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "gone"),
        };
        let err = cause.context("pose 3");
        assert_eq!(err.to_string(), "pose 3");
        assert_eq!(
            err.chain().to_string(),
            "pose 3: reading /x/result.json: gone"
        );
        let flag = RunError::argument("--hold", -1.0, "must be positive");
        assert_eq!(flag.to_string(), "--hold -1: must be positive");
        let field = RunError::invalid("fall.episodes", 2, "must be at least 4");
        assert_eq!(field.to_string(), "fall.episodes = 2: must be at least 4");
    }
}
