//! PPO's hyper-parameters: a preset's `[ppo]` table, CleanRL's
//! `ppo_continuous_action.py` defaults unless a field says otherwise.

use serde::{Deserialize, Serialize};

use crate::LearnError;
use crate::nn::{Activation, Init, MlpConfig};

/// PPO's settings (a preset's `learner = "ppo"` table). Every field has a
/// default, so a preset names only what it changes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// The budget (environment steps, all environments together); default
    /// 1 000 000, CleanRL's. The learning rate anneals over it.
    pub total_steps: u64,
    /// Environments stepped side by side (one rayon task each); default 8.
    pub num_envs: usize,
    /// Steps each environment takes a rollout (CleanRL's `num_steps`);
    /// default 256, so a batch is `num_envs * rollout_steps` = 2048 steps,
    /// CleanRL's batch.
    pub rollout_steps: usize,
    /// Discount per step, in [0, 1]; default 0.99.
    pub gamma: f32,
    /// GAE's λ (Schulman et al. 2016), in [0, 1]; default 0.95.
    pub gae_lambda: f32,
    /// Passes over a batch (CleanRL's `update_epochs`); default 10.
    pub update_epochs: usize,
    /// Minibatches a pass splits the batch into; must divide the batch and
    /// leave at least 2 samples each; default 32 (64 samples).
    pub minibatches: usize,
    /// The surrogate's clip ε on the probability ratio; default 0.2.
    pub clip_coef: f32,
    /// Clip the value loss around the rollout's values by `clip_coef`, as
    /// CleanRL's `clip_vloss`; default true.
    pub clip_value_loss: bool,
    /// Weight of the entropy bonus; default 0.0.
    pub ent_coef: f32,
    /// Weight of the value loss; default 0.5.
    pub vf_coef: f32,
    /// The global gradient-norm bound over actor, log-std and critic; default 0.5.
    pub max_grad_norm: f32,
    /// Adam's step size at the start; default 3e-4.
    pub learning_rate: f32,
    /// Anneal the learning rate linearly to 0 over `total_steps`; default true.
    pub anneal_lr: bool,
    /// Adam's ε; default 1e-5, CleanRL's (PyTorch's default is 1e-8).
    pub adam_epsilon: f32,
    /// Hidden widths of the actor and of the critic (tanh each); default [64, 64].
    pub hidden: Vec<usize>,
    /// The Gaussian's first log standard deviation (state-independent,
    /// learned; log of action units); default 0.0.
    pub init_log_std: f32,
    /// Normalise observations by their running mean and std (clipped to ±10),
    /// as Gymnasium's `NormalizeObservation`; default true.
    pub normalize_observations: bool,
    /// Divide rewards by the running std of each environment's discounted
    /// return, as Gymnasium's `NormalizeReward`; default true.
    pub normalize_rewards: bool,
    /// Normalised rewards are clipped to ± this; default 10.
    pub reward_clip: f32,
    /// Stop an update's epochs early once the approximate KL exceeds this;
    /// default none (CleanRL's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_kl: Option<f32>,
    /// Every this many iterations, all environments are reset from derived
    /// seeds and a checkpoint is written (environments cannot be saved, so
    /// this is where a run stops and resumes bit for bit); default 8.
    pub episode_sync_iterations: u64,
    /// Start from another run's networks instead of fresh ones (fine-tuning:
    /// the command walker from the walk straight on); default none. Set by
    /// the runner, which knows how the two observations line up.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub warm_start: Option<WarmStart>,
    /// Weight of the mirror loss `mean_j (μ(s) - M_a μ(M_s s))_j²`, which pays the
    /// policy for acting as its own mirror image (the symmetry loss of Yu, Turk and
    /// Liu 2018, "Learning Symmetric and Low-Energy Locomotion", and of Mittal et
    /// al. 2024): what it does for a walking step to the left it does mirrored for
    /// one to the right. Default 0: off. Needs `mirror` (refused without one when
    /// the learner is built).
    #[serde(skip_serializing_if = "is_zero")]
    pub mirror_coef: f32,
    /// The mirror image of an observation and of an action, for the mirror loss;
    /// default none. Set by the runner, which knows what the components are.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mirror: Option<MirrorMaps>,
}

fn is_zero(x: &f32) -> bool {
    *x == 0.0
}

/// A left-right mirror image of observations and actions, component by component:
/// the image's component `k` is `sign * x[from]` of the pair `[from, sign]` at `k`
/// (a joint's angle moved to its twin, a roll or a yaw rate negated, the phase clock
/// half a cycle on). Applied twice it gives the vector back.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MirrorMaps {
    /// One `[from, sign]` per observation component.
    pub observation: Vec<(usize, f32)>,
    /// One `[from, sign]` per action component.
    pub action: Vec<(usize, f32)>,
}

impl MirrorMaps {
    /// The mirror image of `rows` (each `map.len()` long) by `map`, into `out`.
    pub fn apply(map: &[(usize, f32)], rows: &[f32], out: &mut Vec<f32>) {
        out.clear();
        for row in rows.chunks_exact(map.len()) {
            out.extend(map.iter().map(|&(from, sign)| sign * row[from]));
        }
    }

    /// Refused unless each map has `dims` components, names components in range
    /// with a sign of ±1, and is its own inverse.
    pub fn validate(&self, observation_dims: usize, action_dims: usize) -> Result<(), LearnError> {
        for (field, map, dims) in [
            ("mirror.observation", &self.observation, observation_dims),
            ("mirror.action", &self.action, action_dims),
        ] {
            let bad = |value: String, expected| LearnError::BadConfig {
                learner: "ppo",
                field,
                value,
                expected,
            };
            if map.len() != dims {
                return Err(bad(
                    format!("{} components", map.len()),
                    "one per component of the space",
                ));
            }
            for (k, &(from, sign)) in map.iter().enumerate() {
                if from >= dims || sign.abs() != 1.0 {
                    return Err(bad(
                        format!("[{from}, {sign}] at {k}"),
                        "a component of the space and a sign of 1 or -1",
                    ));
                }
                let (back, back_sign) = map[from];
                if back != k || back_sign != sign {
                    return Err(bad(
                        format!("[{from}, {sign}] at {k} and [{back}, {back_sign}] at {from}"),
                        "a map that is its own inverse",
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Where a warm start's networks come from, and how its observation maps onto
/// this run's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WarmStart {
    /// The source run's PPO checkpoint ([`super::PPO_CHECKPOINT_FILE`]).
    pub checkpoint: std::path::PathBuf,
    /// The source's observation size.
    pub source_inputs: usize,
    /// This run's observation size.
    pub inputs: usize,
    /// Pairs `[this run's component, the source's component it is]` (its
    /// weights, normaliser statistics); a component in no pair is new (zero
    /// weights: the warm-started networks ignore it until they learn to use it).
    pub inputs_from: Vec<[usize; 2]>,
}

impl WarmStart {
    /// For each of this run's components, the source's it is, if any (the
    /// last pair naming a component wins).
    pub fn map(&self) -> Vec<Option<usize>> {
        let mut map = vec![None; self.inputs];
        for &[to, from] in &self.inputs_from {
            if let Some(m) = map.get_mut(to) {
                *m = Some(from);
            }
        }
        map
    }
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            total_steps: 1_000_000,
            num_envs: 8,
            rollout_steps: 256,
            gamma: 0.99,
            gae_lambda: 0.95,
            update_epochs: 10,
            minibatches: 32,
            clip_coef: 0.2,
            clip_value_loss: true,
            ent_coef: 0.0,
            vf_coef: 0.5,
            max_grad_norm: 0.5,
            learning_rate: 3e-4,
            anneal_lr: true,
            adam_epsilon: 1e-5,
            hidden: vec![64, 64],
            init_log_std: 0.0,
            normalize_observations: true,
            normalize_rewards: true,
            reward_clip: 10.0,
            target_kl: None,
            episode_sync_iterations: 8,
            warm_start: None,
            mirror_coef: 0.0,
            mirror: None,
        }
    }
}

impl PpoConfig {
    /// Steps an iteration collects (`num_envs * rollout_steps`).
    pub fn batch_size(&self) -> usize {
        self.num_envs * self.rollout_steps
    }

    /// Samples a minibatch holds.
    pub fn minibatch_size(&self) -> usize {
        self.batch_size() / self.minibatches.max(1)
    }

    /// Iterations the budget buys (the last may pass it): the learning
    /// rate's annealing horizon.
    pub fn iterations(&self) -> u64 {
        self.total_steps
            .div_ceil(self.batch_size().max(1) as u64)
            .max(1)
    }

    /// The mirror image the update's mirror loss uses: `mirror` when
    /// `mirror_coef` is above 0, none otherwise.
    pub fn active_mirror(&self) -> Option<&MirrorMaps> {
        self.mirror.as_ref().filter(|_| self.mirror_coef > 0.0)
    }

    /// Checks every field's range, naming the first out of it.
    pub fn validate(&self) -> Result<(), LearnError> {
        let bad = |field, value: String, expected| {
            Err(LearnError::BadConfig {
                learner: "ppo",
                field,
                value,
                expected,
            })
        };
        let positive = |x: f32| x > 0.0 && x.is_finite();
        let unit = |x: f32| (0.0..=1.0).contains(&x);
        if self.num_envs == 0 {
            return bad("num_envs", "0".into(), "at least 1");
        }
        if self.rollout_steps == 0 {
            return bad("rollout_steps", "0".into(), "at least 1");
        }
        if !unit(self.gamma) {
            return bad("gamma", self.gamma.to_string(), "in [0, 1]");
        }
        if !unit(self.gae_lambda) {
            return bad("gae_lambda", self.gae_lambda.to_string(), "in [0, 1]");
        }
        if self.update_epochs == 0 {
            return bad("update_epochs", "0".into(), "at least 1");
        }
        let batch = self.batch_size();
        if self.minibatches == 0
            || !batch.is_multiple_of(self.minibatches)
            || batch / self.minibatches < 2
        {
            let expected = "a divisor of num_envs * rollout_steps leaving 2 or more samples each";
            return bad("minibatches", self.minibatches.to_string(), expected);
        }
        let coefficients = [
            ("clip_coef", self.clip_coef, "positive"),
            ("max_grad_norm", self.max_grad_norm, "positive"),
            ("learning_rate", self.learning_rate, "positive"),
            ("adam_epsilon", self.adam_epsilon, "positive"),
            ("reward_clip", self.reward_clip, "positive"),
        ];
        for (field, value, expected) in coefficients {
            if !positive(value) {
                return bad(field, value.to_string(), expected);
            }
        }
        for (field, value) in [("ent_coef", self.ent_coef), ("vf_coef", self.vf_coef)] {
            if !(value >= 0.0 && value.is_finite()) {
                return bad(field, value.to_string(), "finite and 0 or more");
            }
        }
        if !self.init_log_std.is_finite() {
            return bad("init_log_std", self.init_log_std.to_string(), "finite");
        }
        if let Some(kl) = self.target_kl.filter(|&kl| !positive(kl)) {
            return bad("target_kl", kl.to_string(), "positive (or absent)");
        }
        if self.episode_sync_iterations == 0 {
            return bad("episode_sync_iterations", "0".into(), "at least 1");
        }
        if self.hidden.contains(&0) {
            return bad("hidden", format!("{:?}", self.hidden), "widths above 0");
        }
        if !(self.mirror_coef >= 0.0 && self.mirror_coef.is_finite()) {
            let value = self.mirror_coef.to_string();
            return bad("mirror_coef", value, "finite and 0 or more");
        }
        Ok(())
    }

    /// A `inputs`-hidden(tanh)-`outputs`(linear) network, the shape of both
    /// the actor's mean and the critic. `Init` is recorded but unused: PPO
    /// draws orthogonal weights itself (see `init.rs`).
    pub(super) fn network(&self, inputs: usize, outputs: usize) -> MlpConfig {
        let mut layers: Vec<(usize, Activation)> =
            self.hidden.iter().map(|&w| (w, Activation::Tanh)).collect();
        layers.push((outputs, Activation::Linear));
        MlpConfig::new(inputs, &layers, Init::TorchDefault)
    }
}
