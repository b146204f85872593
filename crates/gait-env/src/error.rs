//! The one error type of the contract.

use crate::EnvId;

/// Why an environment could not reset or step.
///
/// Every variant carries the offending values, so that a log line says what
/// went wrong without a debugger.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EnvError {
    /// The action index is not in `0..n_actions` of a discrete space.
    #[error("action {action} is out of range: the action space has {n_actions} actions")]
    ActionOutOfRange {
        /// The action that was asked for.
        action: usize,
        /// The size of the discrete action space.
        n_actions: usize,
    },
    /// The action is masked out in the current state.
    #[error("action {action} is masked in the current state")]
    MaskedAction {
        /// The action that was asked for.
        action: usize,
    },
    /// A box action has the wrong number of components.
    #[error("action has {len} components: the action space is a box of {dim}")]
    ActionShape {
        /// Components given.
        len: usize,
        /// Components of the box.
        dim: usize,
    },
    /// A box action holds a NaN or an infinity.
    #[error("action component {index} is {value}, not a finite number")]
    ActionNotFinite {
        /// The component.
        index: usize,
        /// Its value.
        value: f32,
    },
    /// A box action lies outside the box.
    #[error("action component {index} = {value} is outside the box [{low}, {high}]")]
    ActionOutsideBox {
        /// The component.
        index: usize,
        /// Its value.
        value: f32,
        /// The component's lower bound.
        low: f32,
        /// The component's upper bound.
        high: f32,
    },
    /// `step` was called before `reset`, or after the episode ended.
    #[error("step called on {id} with no episode running (call reset first)")]
    NeedsReset {
        /// The environment.
        id: EnvId,
    },
    /// The simulation produced a non-finite value.
    #[error("{id} diverged: observation component {index} is {value}")]
    Diverged {
        /// The environment.
        id: EnvId,
        /// The component of the observation that is not finite.
        index: usize,
        /// Its value (NaN or infinite).
        value: f32,
    },
    /// A failure inside the environment's own machinery (physics, sensors).
    #[error("{id}: {message}")]
    Backend {
        /// The environment.
        id: EnvId,
        /// What failed, in the backend's words.
        message: String,
    },
}
