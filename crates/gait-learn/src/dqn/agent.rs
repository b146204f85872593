//! The DQN's state, its construction, epsilon-greedy action selection and
//! target syncs; one update is in `update.rs`, the loop in `train.rs`.

use gait_env::{ActionMask, Discrete, Env};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::metrics::MetricsSeen;
use super::replay::{Batch, ReplayBuffer};
use super::update::masked_argmax;
use super::{DqnConfig, DqnError};
use crate::derive_rng;
use crate::nn::{LayerConfig, Mlp, MlpConfig, Network, Optimizer, Tape};

/// Step, update and episode counters of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    /// Environment steps taken.
    pub steps: u64,
    /// Gradient updates made.
    pub updates: u64,
    /// Episodes finished.
    pub episodes: u64,
    /// Target-network syncs made.
    pub target_syncs: u64,
}

/// The episode in progress: enough to rebuild the environment on resume by a
/// seeded reset and a replay of its actions.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Episode {
    /// Whether an episode is running (false before the first reset).
    pub started: bool,
    /// The seed of its reset.
    pub seed: u64,
    /// The actions taken so far.
    pub actions: Vec<u32>,
    /// The current observation.
    pub observation: Vec<f32>,
    /// The sum of rewards so far.
    pub return_: f64,
    /// Per-term reward sums, in first-seen order.
    pub terms: Vec<(String, f64)>,
}

/// Sums of training statistics since the last metrics line.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Window {
    pub loss_sum: f64,
    pub q_sum: f64,
    pub updates: u64,
    /// Wall time of the updates timed since the last line, seconds (a measurement,
    /// not state: not checkpointed, so a resumed window times only its own updates).
    pub update_seconds: f64,
    /// How many updates `update_seconds` covers.
    pub timed_updates: u64,
}

/// Buffers reused by every update; never saved.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    pub(crate) batch: Batch,
    pub(crate) tape: Tape,
    pub(crate) tape_target: Tape,
    /// `[s; s']` rows fed to the Q-network.
    pub(crate) input: Vec<f32>,
    /// Its output.
    pub(crate) q: Vec<f32>,
    pub(crate) td_target: Vec<f32>,
    pub(crate) d_output: Vec<f32>,
    pub(crate) grads: Vec<f32>,
}

/// A DQN agent: Q-network, optional target network, optimiser, replay memory,
/// random streams, counters and the episode in progress. Everything but the
/// scratch buffers goes into a checkpoint.
#[derive(Debug, Clone)]
pub struct Dqn {
    pub(crate) config: DqnConfig,
    pub(crate) seed: u64,
    pub(crate) env_id: String,
    pub(crate) q_network: Mlp,
    pub(crate) target_network: Option<Mlp>,
    pub(crate) optimizer: Optimizer,
    pub(crate) replay: ReplayBuffer,
    /// Epsilon draws and random actions.
    pub(crate) explore_rng: ChaCha8Rng,
    /// Minibatch sampling.
    pub(crate) replay_rng: ChaCha8Rng,
    pub(crate) counters: Counters,
    pub(crate) episode: Episode,
    pub(crate) window: Window,
    /// Whether the environment is known to be in `episode`'s state (false
    /// after a resume until the episode is replayed).
    pub(crate) env_in_sync: bool,
    /// How much of `metrics.jsonl` the last checkpoint had seen.
    pub(crate) metrics_seen: MetricsSeen,
    pub(crate) scratch: Scratch,
}

impl Dqn {
    /// A fresh agent for `env`'s observation and action sizes. All random
    /// streams derive from `seed`: `"init"` (weights), `"explore"`, `"replay"`
    /// and `"env"` (the reset seed of each episode).
    pub fn new<E: Env<Space = Discrete>>(
        config: DqnConfig,
        seed: u64,
        env: &E,
    ) -> Result<Self, DqnError> {
        config.validate()?;
        let net = q_network_config(
            &config,
            env.observation_space().dim(),
            env.action_space().n(),
        );
        let q_network = Mlp::new(net, &mut derive_rng(seed, "init"))?;
        let target_network = config.target_network.map(|_| q_network.clone());
        let optimizer = Optimizer::new(config.optimizer, q_network.params().len());
        let replay = ReplayBuffer::new(
            config.buffer_capacity,
            env.observation_space().dim(),
            env.action_space().n(),
        );
        Ok(Self {
            seed,
            env_id: env.id().to_string(),
            q_network,
            target_network,
            optimizer,
            replay,
            explore_rng: derive_rng(seed, "explore"),
            replay_rng: derive_rng(seed, "replay"),
            counters: Counters::default(),
            episode: Episode::default(),
            window: Window::default(),
            env_in_sync: false,
            metrics_seen: MetricsSeen::Lines(0),
            scratch: Scratch::default(),
            config,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &DqnConfig {
        &self.config
    }

    /// The root seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The counters.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// The online Q-network.
    pub fn q_network(&self) -> &Mlp {
        &self.q_network
    }

    /// The replay memory.
    pub fn replay(&self) -> &ReplayBuffer {
        &self.replay
    }

    /// Epsilon at the current step.
    pub fn epsilon(&self) -> f32 {
        self.config.epsilon.at(self.counters.steps)
    }

    /// Epsilon-greedy action: with probability epsilon a uniformly random
    /// allowed action, otherwise the greedy one. One uniform is drawn every
    /// step, so the random stream advances the same way whatever is chosen.
    pub(crate) fn act(&mut self, observation: &[f32], mask: &ActionMask) -> usize {
        let explore = self.explore_rng.random::<f32>() < self.epsilon();
        if explore {
            let allowed: Vec<usize> = mask.allowed().collect();
            return allowed[self.explore_rng.random_range(0..allowed.len())];
        }
        let q = self
            .q_network
            .forward(observation, 1, &mut self.scratch.tape);
        masked_argmax(q, Some(mask.as_slice()))
    }

    /// Moves the target network towards the online one by `tau` (1 = copy).
    pub(crate) fn sync_target(&mut self) {
        if let (Some(target), Some(t)) = (&mut self.target_network, self.config.target_network) {
            let online = self.q_network.params();
            if t.tau >= 1.0 {
                target.params_mut().copy_from_slice(online);
            } else {
                let pairs = target.params_mut().iter_mut().zip(online);
                pairs.for_each(|(p, o)| *p = t.tau * o + (1.0 - t.tau) * *p);
            }
            self.counters.target_syncs += 1;
        }
    }
}

/// The Q-network's [`MlpConfig`] for `inputs` observations and `actions`.
pub(crate) fn q_network_config(config: &DqnConfig, inputs: usize, actions: usize) -> MlpConfig {
    let q = &config.q_network;
    let hidden = q.hidden_units.iter().map(|&units| LayerConfig {
        units,
        activation: q.hidden_activation,
    });
    let output = LayerConfig {
        units: actions,
        activation: q.output_activation,
    };
    MlpConfig {
        inputs,
        layers: hidden.chain([output]).collect(),
        init: q.init,
    }
}
