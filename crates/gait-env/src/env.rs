//! The trait every environment implements.

use crate::{ActionSpace, BoxSpace, EnvError, EnvId, Reward};

/// One action of environment `E`: an index for a discrete space, a vector
/// for a box.
pub type Action<E> = <<E as Env>::Space as ActionSpace>::Action;

/// The mask type of environment `E`'s action space.
pub type Mask<E> = <<E as Env>::Space as ActionSpace>::Mask;

/// What one call to [`Env::step`] returns.
#[derive(Debug, Clone, PartialEq)]
pub struct Step<I> {
    /// The observation after the action, inside [`Env::observation_space`].
    pub observation: Vec<f32>,
    /// The reward as named terms; [`Reward::total`] is what the agent learns from.
    pub reward: Reward,
    /// The task ended (goal reached, fall): the next state has no future value.
    pub terminated: bool,
    /// A limit outside the task ended the episode (time): the next state still
    /// has a future value, so a learner bootstraps from it.
    pub truncated: bool,
    /// Typed, environment-specific information (diagnostics, ground truth).
    pub info: I,
}

impl<I> Step<I> {
    /// Whether the episode is over for either reason.
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// An environment with a box observation space and the action space it names
/// ([`Env::Space`]: [`crate::Discrete`] or a [`BoxSpace`]).
///
/// Contract (checked by [`crate::check_env`]):
/// * `reset(Some(seed))` twice gives the same observation, and the same actions
///   afterwards give the same steps: the environment is a function of its seed
///   and the actions.
/// * `reset(None)` continues the environment's own random stream.
/// * every observation is finite and inside [`Env::observation_space`];
/// * `step` with an action the space refuses ([`ActionSpace::validate`]: a
///   masked or out-of-range index; a box action of the wrong length, with a NaN
///   or outside its bounds) returns that error and leaves the state unchanged;
/// * after a step with `terminated` or `truncated`, `step` needs a `reset`.
pub trait Env {
    /// The typed information attached to each step.
    type Info: Clone + std::fmt::Debug;

    /// The versioned id, e.g. `CartPole-v1`.
    fn id(&self) -> &EnvId;

    /// The observation space.
    fn observation_space(&self) -> &BoxSpace;

    /// The action space: [`crate::Discrete`] or a [`BoxSpace`].
    type Space: ActionSpace;

    /// The action space.
    fn action_space(&self) -> &Self::Space;

    /// The actions allowed in the current state (a discrete space's
    /// [`crate::ActionMask`]; a box allows every action inside it).
    fn action_mask(&self) -> Mask<Self> {
        self.action_space().full_mask()
    }

    /// Starts an episode; `Some(seed)` re-seeds the environment's random stream.
    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f32>, EnvError>;

    /// Applies `action` and advances one control step.
    fn step(&mut self, action: Action<Self>) -> Result<Step<Self::Info>, EnvError>;
}

/// Checks an observation for non-finite values, as environments must before
/// returning it (a diverging simulation is an error, never a NaN).
pub(crate) fn check_finite(id: &EnvId, observation: &[f32]) -> Result<(), EnvError> {
    match observation.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(EnvError::Diverged {
            id: id.clone(),
            index,
            value: observation[index],
        }),
        None => Ok(()),
    }
}
