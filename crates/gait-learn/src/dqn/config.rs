//! The DQN configuration, its two presets and its validation.

use serde::{Deserialize, Serialize};

use crate::nn::{Activation, Init, OptimizerConfig};

use super::DqnError;

/// The regression loss on the temporal-difference error `q(s, a) - y`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Loss {
    /// What the paper's Keras `fit` computes: mean squared error over *all*
    /// outputs of the target vector `Y`, whose entries other than the chosen
    /// action equal the network's own prediction. Those entries have zero
    /// error, so this is the squared TD error averaged over batch and actions
    /// (`Mse` divided by the number of actions).
    MseAllActions,
    /// Squared TD error of the chosen action, averaged over the batch.
    Mse,
    /// Huber loss of the TD error (quadratic within `huber_delta`, linear
    /// outside), averaged over the batch (Mnih et al. 2015's error clipping).
    Huber,
}

/// A target network (Mnih et al. 2015): a lagged copy of the Q-network that
/// computes the bootstrap value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetNetwork {
    /// Environment steps between syncs (steps, > 0).
    pub interval_steps: u64,
    /// Sync weight: `target = tau * online + (1 - tau) * target`; 1 is a hard
    /// copy, below 1 Polyak averaging (dimensionless, in (0, 1]).
    pub tau: f32,
}

/// Epsilon-greedy exploration, decayed linearly with the environment steps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EpsilonSchedule {
    /// Epsilon at step 0 (probability, in [0, 1]).
    pub start: f32,
    /// Epsilon from `decay_steps` on (probability, in [0, 1]).
    pub end: f32,
    /// Environment steps of the linear decay from `start` to `end` (steps).
    pub decay_steps: u64,
}

impl EpsilonSchedule {
    /// Epsilon after `step` environment steps.
    ///
    /// ```
    /// let s = gait_learn::dqn::EpsilonSchedule { start: 1.0, end: 0.0, decay_steps: 100 };
    /// assert_eq!(s.at(0), 1.0);
    /// assert_eq!(s.at(25), 0.75);
    /// assert_eq!(s.at(100), 0.0);
    /// assert_eq!(s.at(1_000), 0.0);
    /// ```
    pub fn at(&self, step: u64) -> f32 {
        if step >= self.decay_steps {
            return self.end;
        }
        let fraction = step as f64 / self.decay_steps as f64;
        (f64::from(self.start) + fraction * (f64::from(self.end) - f64::from(self.start))) as f32
    }
}

/// The hidden layers and output activation of the Q-network; the input and
/// output sizes come from the environment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QNetworkConfig {
    /// Units of each hidden layer, input side first (neurons); paper and
    /// tuned `[165, 120]` (level 1; level 2 uses `[150, 120]`).
    pub hidden_units: Vec<usize>,
    /// Activation of the hidden layers; paper and tuned `tanh`.
    pub hidden_activation: Activation,
    /// Activation of the output layer (one unit per action); paper and tuned
    /// `linear` (the paper prints `relu` for level 2).
    pub output_activation: Activation,
    /// Weight initialisation; paper `glorot_uniform` (Keras), tuned
    /// `torch_default`.
    pub init: Init,
}

/// Every hyper-parameter of a DQN run; see `docs/dqn.md`.
///
/// Deserialise it from the `[dqn]` table of a preset file with
/// [`DqnConfig::from_toml`]. A field left out takes its value from
/// [`DqnConfig::paper`] (so an absent `target_network` or `max_grad_norm`
/// means none); an unknown field is an error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DqnConfig {
    /// Discount factor (dimensionless, in [0, 1]); paper 0.9, tuned 0.99.
    pub gamma: f32,
    /// Replay ring capacity (transitions); the oldest is overwritten when full.
    /// Paper 60, tuned 20 000.
    pub buffer_capacity: usize,
    /// Transitions per minibatch; paper 30, tuned 64.
    pub batch_size: usize,
    /// Environment steps before the first update (steps, >= `batch_size`).
    /// Paper 60: train once the buffer is full. Tuned 500.
    pub learning_starts: u64,
    /// Environment steps between training phases (steps, > 0); paper 1,
    /// tuned 1 (on the robot a simulated step costs far more than an update).
    pub train_frequency: u64,
    /// Gradient updates per training phase (updates, > 0); paper and tuned 1.
    pub gradient_steps: u32,
    /// The target network, or none (the paper bootstraps from the Q-network
    /// itself); tuned: hard sync every 250 steps.
    pub target_network: Option<TargetNetwork>,
    /// Double DQN (van Hasselt et al. 2016): the online network picks the next
    /// action, the target network values it. Needs `target_network`. Paper
    /// false, tuned true.
    pub double_dqn: bool,
    /// The loss on the TD error; paper `mse_all_actions`, tuned `huber`.
    pub loss: Loss,
    /// Width of the quadratic zone of the Huber loss (Q units); paper and
    /// tuned 1.
    pub huber_delta: f32,
    /// Clip the gradient to this global L2 norm, or not at all; paper none,
    /// tuned 10.
    pub max_grad_norm: Option<f32>,
    /// The optimiser and its learning rate; paper RMSprop 1e-3, tuned Adam
    /// 5e-4.
    pub optimizer: OptimizerConfig,
    /// Exploration schedule; paper 1 -> 0 over 2 000 steps, tuned 1 -> 0.05
    /// over 4 000 steps.
    pub epsilon: EpsilonSchedule,
    /// Restrict `max_a' Q(s', a')` to the actions allowed in `s'`; paper false
    /// (its max runs over all actions), tuned true.
    pub mask_bootstrap: bool,
    /// The Q-network's hidden layers.
    pub q_network: QNetworkConfig,
    /// Environment steps of a run (steps, > 0); paper 6 000, tuned 32 000 (one
    /// pose).
    pub total_steps: u64,
    /// Environment steps between checkpoints during a run (steps; 0 = only at
    /// the end and on interruption); paper 0, tuned 2 000.
    pub checkpoint_interval: u64,
    /// Environment steps between training-metrics lines (steps, > 0); paper
    /// 100, tuned 200.
    pub log_interval: u64,
}

impl Default for DqnConfig {
    fn default() -> Self {
        Self::paper()
    }
}

/// The largest replay a preset may ask for, transitions.
pub const MAX_BUFFER_CAPACITY: usize = 10_000_000;
/// The most environment steps a preset may ask for.
pub const MAX_TOTAL_STEPS: u64 = 1_000_000_000;
/// The most hidden layers of a Q-network.
pub const MAX_HIDDEN_LAYERS: usize = 16;
/// The most units of a hidden layer.
pub const MAX_LAYER_UNITS: usize = 4096;

impl DqnConfig {
    /// The paper's figure 15, with the pose network 4-165(tanh)-120(tanh)-20.
    ///
    /// Where the paper is silent (optimiser, learning rate, epsilon schedule,
    /// run length) the choice is listed as a deviation in `docs/dqn.md`.
    pub fn paper() -> Self {
        Self {
            gamma: 0.9,
            buffer_capacity: 60,
            batch_size: 30,
            learning_starts: 60,
            train_frequency: 1,
            gradient_steps: 1,
            target_network: None,
            double_dqn: false,
            loss: Loss::MseAllActions,
            huber_delta: 1.0,
            max_grad_norm: None,
            optimizer: OptimizerConfig::rms_prop(1e-3),
            // Over each network's 5 000 steps: the `paper` preset restarts a pose's
            // learner with a fresh network every 5 000 steps until it succeeds.
            epsilon: EpsilonSchedule {
                start: 1.0,
                end: 0.0,
                decay_steps: 5_000,
            },
            mask_bootstrap: false,
            q_network: QNetworkConfig {
                hidden_units: vec![165, 120],
                hidden_activation: Activation::Tanh,
                output_activation: Activation::Linear,
                init: Init::GlorotUniform,
            },
            total_steps: 50_000,
            checkpoint_interval: 0,
            log_interval: 100,
        }
    }

    /// A modern DQN: target network, Double DQN, Huber loss, gradient
    /// clipping, larger replay, learning starts, linear epsilon schedule.
    pub fn tuned() -> Self {
        Self {
            gamma: 0.99,
            buffer_capacity: 20_000,
            batch_size: 64,
            learning_starts: 500,
            train_frequency: 1,
            gradient_steps: 1,
            target_network: Some(TargetNetwork {
                interval_steps: 250,
                tau: 1.0,
            }),
            double_dqn: true,
            loss: Loss::Huber,
            huber_delta: 1.0,
            max_grad_norm: Some(10.0),
            optimizer: OptimizerConfig::adam(5e-4),
            epsilon: EpsilonSchedule {
                start: 1.0,
                end: 0.05,
                decay_steps: 4_000,
            },
            mask_bootstrap: true,
            q_network: QNetworkConfig {
                hidden_units: vec![165, 120],
                hidden_activation: Activation::Tanh,
                output_activation: Activation::Linear,
                init: Init::TorchDefault,
            },
            total_steps: 32_000,
            checkpoint_interval: 2_000,
            log_interval: 200,
        }
    }

    /// Reads the `[dqn]` table of a TOML document; other top-level tables are
    /// ignored (they belong to other parts of the program), unknown keys
    /// inside `[dqn]` are refused.
    pub fn from_toml(text: &str) -> Result<Self, DqnError> {
        #[derive(Deserialize)]
        struct File {
            dqn: DqnConfig,
        }
        let file: File = toml::from_str(text).map_err(|e| DqnError::Config(e.to_string()))?;
        file.dqn.validate()?;
        Ok(file.dqn)
    }

    /// The `[dqn]` table of this configuration as TOML.
    pub fn to_toml(&self) -> String {
        #[derive(Serialize)]
        struct File<'a> {
            dqn: &'a DqnConfig,
        }
        toml::to_string(&File { dqn: self }).expect("a DqnConfig always serialises")
    }

    /// Checks every field once; the error names the field and its value.
    pub fn validate(&self) -> Result<(), DqnError> {
        let bad = |field: &'static str, value: String, rule: &'static str| {
            Err(DqnError::InvalidField { field, value, rule })
        };
        let unit = |x: f32| (0.0..=1.0).contains(&x);
        if !unit(self.gamma) {
            return bad("gamma", self.gamma.to_string(), "must be in [0, 1]");
        }
        // Sizes are bounded so that no preset can allocate without limit: a replay of
        // 10 million transitions of a few dozen floats is gigabytes already.
        if self.buffer_capacity > MAX_BUFFER_CAPACITY {
            return bad(
                "buffer_capacity",
                self.buffer_capacity.to_string(),
                "must be at most 10000000 transitions",
            );
        }
        if self.total_steps > MAX_TOTAL_STEPS {
            return bad(
                "total_steps",
                self.total_steps.to_string(),
                "must be at most 1000000000",
            );
        }
        if self.batch_size == 0 {
            return bad("batch_size", "0".into(), "must be > 0");
        }
        if self.batch_size > self.buffer_capacity {
            let value = format!(
                "{} (buffer_capacity = {})",
                self.batch_size, self.buffer_capacity
            );
            return bad("batch_size", value, "must not exceed buffer_capacity");
        }
        if self.learning_starts < self.batch_size as u64 {
            let value = format!(
                "{} (batch_size = {})",
                self.learning_starts, self.batch_size
            );
            return bad("learning_starts", value, "must be >= batch_size");
        }
        if self.train_frequency == 0 {
            return bad("train_frequency", "0".into(), "must be > 0");
        }
        if self.gradient_steps == 0 {
            return bad("gradient_steps", "0".into(), "must be > 0");
        }
        if let Some(t) = self.target_network {
            if t.interval_steps == 0 {
                return bad("target_network.interval_steps", "0".into(), "must be > 0");
            }
            if !(t.tau > 0.0 && t.tau <= 1.0) {
                return bad("target_network.tau", t.tau.to_string(), "must be in (0, 1]");
            }
        } else if self.double_dqn {
            return bad("double_dqn", "true".into(), "needs a target_network");
        }
        if self.huber_delta.is_nan() || self.huber_delta <= 0.0 {
            return bad("huber_delta", self.huber_delta.to_string(), "must be > 0");
        }
        if let Some(norm) = self.max_grad_norm
            && (norm.is_nan() || norm <= 0.0)
        {
            return bad("max_grad_norm", norm.to_string(), "must be > 0");
        }
        let lr = self.optimizer.learning_rate();
        if lr.is_nan() || lr <= 0.0 {
            return bad("optimizer.learning_rate", lr.to_string(), "must be > 0");
        }
        let e = self.epsilon;
        if !unit(e.start) || !unit(e.end) {
            return bad(
                "epsilon",
                format!("start {} end {}", e.start, e.end),
                "must be in [0, 1]",
            );
        }
        let units = &self.q_network.hidden_units;
        if units.len() > MAX_HIDDEN_LAYERS || units.iter().any(|&u| u > MAX_LAYER_UNITS) {
            return bad(
                "q_network.hidden_units",
                format!("{units:?}"),
                "at most 16 layers of at most 4096 units",
            );
        }
        if self.q_network.hidden_units.contains(&0) {
            let value = format!("{:?}", self.q_network.hidden_units);
            return bad("q_network.hidden_units", value, "no layer may have 0 units");
        }
        if self.total_steps == 0 {
            return bad("total_steps", "0".into(), "must be > 0");
        }
        if self.log_interval == 0 {
            return bad("log_interval", "0".into(), "must be > 0");
        }
        Ok(())
    }
}
