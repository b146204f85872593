//! The DQN's state and its two primitive operations: choose an action and
//! make one gradient update. The loop that calls them is in `train.rs`.

use gait_env::{ActionMask, Env};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::replay::{Batch, ReplayBuffer};
use super::{DqnConfig, DqnError, Loss};
use crate::derive_rng;
use crate::nn::{LayerConfig, Mlp, MlpConfig, Network, Optimizer, Tape, clip_grad_norm};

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
}

/// Buffers reused by every update; never saved.
#[derive(Debug, Clone, Default)]
struct Scratch {
    batch: Batch,
    tape: Tape,
    tape_target: Tape,
    /// `[s; s']` rows fed to the Q-network.
    input: Vec<f32>,
    /// Its output.
    q: Vec<f32>,
    td_target: Vec<f32>,
    d_output: Vec<f32>,
    grads: Vec<f32>,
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
    /// Length of `metrics.jsonl` at the last checkpoint (bytes).
    pub(crate) metrics_bytes: u64,
    scratch: Scratch,
}

impl Dqn {
    /// A fresh agent for `env`'s observation and action sizes. All random
    /// streams derive from `seed`: `"init"` (weights), `"explore"`, `"replay"`
    /// and `"env"` (the reset seed of each episode).
    pub fn new<E: Env>(config: DqnConfig, seed: u64, env: &E) -> Result<Self, DqnError> {
        config.validate()?;
        let net = q_network_config(&config, env.observation_space().dim(), env.n_actions());
        let q_network = Mlp::new(net, &mut derive_rng(seed, "init"))?;
        let target_network = config.target_network.map(|_| q_network.clone());
        let optimizer = Optimizer::new(config.optimizer, q_network.params().len());
        let replay = ReplayBuffer::new(
            config.buffer_capacity,
            env.observation_space().dim(),
            env.n_actions(),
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
            metrics_bytes: 0,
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

    /// One gradient update on a minibatch sampled from the replay memory
    /// (which must hold at least `batch_size` transitions); returns
    /// `(loss, mean Q(s, a) over the batch)`. [`super::train`] calls it; it is
    /// public for benchmarks and custom loops.
    pub fn update(&mut self) -> Result<(f32, f32), DqnError> {
        let c = &self.config;
        let (b, n, d) = (c.batch_size, self.replay.n_actions, self.replay.obs_dim);
        let s = &mut self.scratch;
        self.replay.sample(b, &mut self.replay_rng, &mut s.batch);

        // Q(s) and, when the online network is needed on s' (the paper's
        // bootstrap, Double DQN's argmax), Q(s') in one forward pass over the
        // 2b rows [s; s']: same parameters, half the per-call overhead.
        let online_on_next = self.target_network.is_none() || c.double_dqn;
        s.input.clear();
        s.input.extend_from_slice(&s.batch.observations);
        if online_on_next {
            s.input.extend_from_slice(&s.batch.next_observations);
        }
        let rows = if online_on_next { 2 * b } else { b };
        s.q.clear();
        s.q.extend_from_slice(self.q_network.forward(&s.input, rows, &mut s.tape));
        let (q_s, q_next_online) = s.q.split_at(b * n);

        // The bootstrap value of each next state: max over the Q-network itself
        // (paper), max over the target network, or the target network at the
        // online network's argmax (Double DQN, van Hasselt et al. 2016).
        let masks = c.mask_bootstrap.then_some(s.batch.next_masks.as_slice());
        let row_mask = |i: usize| masks.map(|m| &m[i * n..(i + 1) * n]);
        let next = &s.batch.next_observations;
        s.td_target.clear();
        match &self.target_network {
            None => {
                let values = (0..b).map(|i| masked_max(row(q_next_online, i, n), row_mask(i)));
                s.td_target.extend(values);
            }
            Some(target) => {
                let q_target = target.forward(next, b, &mut s.tape_target);
                for i in 0..b {
                    s.td_target.push(if c.double_dqn {
                        let best = masked_argmax(row(q_next_online, i, n), row_mask(i));
                        row(q_target, i, n)[best]
                    } else {
                        masked_max(row(q_target, i, n), row_mask(i))
                    });
                }
            }
        }
        let batch = &s.batch;
        for ((y, r), terminated) in s
            .td_target
            .iter_mut()
            .zip(&batch.rewards)
            .zip(&batch.terminated)
        {
            // Terminated: y = r. Otherwise (also truncated): y = r + gamma max Q(s').
            *y = r + c.gamma * (1.0 - terminated) * *y;
        }

        // dL/dQ on the chosen actions only (the paper's Y vector equals the
        // prediction elsewhere, so its error is zero there).
        s.d_output.clear();
        s.d_output.resize(b * n, 0.0);
        let scale = if c.loss == Loss::MseAllActions {
            (b * n) as f32
        } else {
            b as f32
        };
        let (mut loss, mut q_sum) = (0.0f32, 0.0f32);
        for (i, &y) in s.td_target.iter().enumerate() {
            let j = i * n + batch.actions[i];
            let td = q_s[j] - y;
            q_sum += q_s[j];
            let (l, g) = match c.loss {
                Loss::Mse | Loss::MseAllActions => (td * td, 2.0 * td),
                Loss::Huber if td.abs() <= c.huber_delta => (0.5 * td * td, td),
                Loss::Huber => {
                    let delta = c.huber_delta;
                    (delta * (td.abs() - 0.5 * delta), delta * td.signum())
                }
            };
            loss += l / scale;
            s.d_output[j] = g / scale;
        }
        if !loss.is_finite() {
            return Err(DqnError::Diverged {
                update: self.counters.updates,
                loss,
            });
        }

        // Backward through the rows of s only, clip, one optimiser step.
        s.tape.keep_rows(b);
        s.grads.resize(self.q_network.params().len(), 0.0);
        let input = &s.input[..b * d];
        self.q_network
            .backward(input, &mut s.tape, &s.d_output, &mut s.grads);
        if let Some(max_norm) = c.max_grad_norm {
            clip_grad_norm(&mut s.grads, max_norm);
        }
        self.optimizer.step(self.q_network.params_mut(), &s.grads);
        self.counters.updates += 1;
        Ok((loss, q_sum / b as f32))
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

/// The index of the largest value among allowed entries (all entries if the
/// mask is absent or allows none); ties go to the lowest index.
pub(crate) fn masked_argmax(values: &[f32], mask: Option<&[bool]>) -> usize {
    let allowed = |i: usize| mask.is_none_or(|m| m[i]);
    let any = (0..values.len()).any(allowed);
    let mut best = None::<usize>;
    for (i, &v) in values.iter().enumerate() {
        if (!any || allowed(i)) && best.is_none_or(|b| v > values[b]) {
            best = Some(i);
        }
    }
    best.unwrap_or(0)
}

/// Row `i` of a row-major matrix with `n` columns.
fn row(q: &[f32], i: usize, n: usize) -> &[f32] {
    &q[i * n..(i + 1) * n]
}

fn masked_max(values: &[f32], mask: Option<&[bool]>) -> f32 {
    values[masked_argmax(values, mask)]
}
