//! The time limit as a wrapper: truncation is not part of any task.

use crate::{Action, BoxSpace, Env, EnvError, EnvId, Mask, Step};

/// The info of a [`TimeLimit`] step: the inner info and the elapsed steps.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeLimitInfo<I> {
    /// The wrapped environment's info.
    pub inner: I,
    /// Steps taken in this episode, including this one.
    pub elapsed_steps: u32,
}

/// Truncates episodes after `max_episode_steps` steps (Gymnasium's `TimeLimit`).
///
/// A step that both terminates and reaches the limit reports `terminated`
/// (and also `truncated`); a learner must not bootstrap from it.
#[derive(Debug, Clone)]
pub struct TimeLimit<E> {
    inner: E,
    max_episode_steps: u32,
    elapsed_steps: u32,
    // Set once the limit truncated an episode: the inner environment may still
    // run, but the contract says the episode is over until the next reset.
    truncated: bool,
}

impl<E: Env> TimeLimit<E> {
    /// Wraps `inner`, truncating after `max_episode_steps` (steps, > 0).
    pub fn new(inner: E, max_episode_steps: u32) -> Self {
        assert!(max_episode_steps > 0, "a time limit of 0 steps");
        Self {
            inner,
            max_episode_steps,
            elapsed_steps: 0,
            truncated: false,
        }
    }

    /// The limit in steps.
    pub fn max_episode_steps(&self) -> u32 {
        self.max_episode_steps
    }

    /// The wrapped environment.
    pub fn inner(&self) -> &E {
        &self.inner
    }
}

impl<E: Env> Env for TimeLimit<E> {
    type Info = TimeLimitInfo<E::Info>;

    fn id(&self) -> &EnvId {
        self.inner.id()
    }

    fn observation_space(&self) -> &BoxSpace {
        self.inner.observation_space()
    }

    type Space = E::Space;

    fn action_space(&self) -> &E::Space {
        self.inner.action_space()
    }

    fn action_mask(&self) -> Mask<E> {
        self.inner.action_mask()
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f32>, EnvError> {
        self.elapsed_steps = 0;
        self.truncated = false;
        self.inner.reset(seed)
    }

    fn step(&mut self, action: Action<E>) -> Result<Step<Self::Info>, EnvError> {
        if self.truncated {
            return Err(EnvError::NeedsReset {
                id: self.inner.id().clone(),
            });
        }
        let step = self.inner.step(action)?;
        self.elapsed_steps += 1;
        self.truncated = step.truncated || self.elapsed_steps >= self.max_episode_steps;
        Ok(Step {
            observation: step.observation,
            reward: step.reward,
            terminated: step.terminated,
            truncated: self.truncated,
            info: TimeLimitInfo {
                inner: step.info,
                elapsed_steps: self.elapsed_steps,
            },
        })
    }
}
