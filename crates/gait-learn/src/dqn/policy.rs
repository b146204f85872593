//! The greedy policy of a trained Q-network, for evaluation.

use std::path::Path;

use gait_env::{ActionMask, Discrete, Env, EnvError};

use super::update::masked_argmax;
use crate::NnError;
use crate::nn::{Mlp, MlpConfig, Network, Tape, load_mlp, save_mlp};

/// `argmax_a Q(s, a)` over the allowed actions.
#[derive(Debug, Clone)]
pub struct GreedyPolicy {
    q_network: Mlp,
    tape: Tape,
}

impl GreedyPolicy {
    /// The greedy policy of `q_network`.
    pub fn new(q_network: Mlp) -> Self {
        Self {
            q_network,
            tape: Tape::new(),
        }
    }

    /// The Q-network.
    pub fn q_network(&self) -> &Mlp {
        &self.q_network
    }

    /// The greedy action for `observation` among the actions `mask` allows
    /// (ties to the lowest index).
    pub fn act(&mut self, observation: &[f32], mask: &ActionMask) -> usize {
        let q = self.q_network.forward(observation, 1, &mut self.tape);
        masked_argmax(q, Some(mask.as_slice()))
    }

    /// Saves the Q-network as safetensors with a config sidecar.
    pub fn save(&self, path: &Path) -> Result<(), NnError> {
        save_mlp(path, &self.q_network)
    }

    /// Loads a policy saved by [`GreedyPolicy::save`]; with `expected`, the
    /// saved network must have that configuration.
    pub fn load(path: &Path, expected: Option<&MlpConfig>) -> Result<Self, NnError> {
        Ok(Self::new(load_mlp(path, expected)?))
    }

    /// Mean undiscounted return over `episodes` greedy episodes, episode `k`
    /// reset with seed `seed + k`.
    pub fn evaluate<E: Env<Space = Discrete>>(
        &mut self,
        env: &mut E,
        episodes: u64,
        seed: u64,
    ) -> Result<f64, EnvError> {
        let mut total = 0.0;
        for k in 0..episodes {
            let mut observation = env.reset(Some(seed.wrapping_add(k)))?;
            loop {
                let action = self.act(&observation, &env.action_mask());
                let step = env.step(action)?;
                total += f64::from(step.reward.total());
                if step.done() {
                    break;
                }
                observation = step.observation;
            }
        }
        Ok(total / episodes.max(1) as f64)
    }
}

impl super::Dqn {
    /// The greedy policy of the current Q-network.
    pub fn policy(&self) -> GreedyPolicy {
        GreedyPolicy::new(self.q_network.clone())
    }
}
