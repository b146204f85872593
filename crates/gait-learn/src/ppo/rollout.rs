//! The rollout buffer, generalised advantage estimation, and the reward
//! normaliser.
//!
//! Rows are time-major: row `t * num_envs + i` is environment `i` at step
//! `t`. `done[row]` says the step of that row ended its episode (terminated
//! or truncated), so the next row of that environment starts a new one.

use crate::ObsNormalizer;

/// One iteration's transitions, and what GAE makes of them.
#[derive(Debug, Clone, Default)]
pub(super) struct Rollout {
    /// Environments side by side.
    pub num_envs: usize,
    /// Normalised observations the actions were chosen on (`rows x obs_dim`).
    pub observations: Vec<f32>,
    /// Their mirror images, normalised by the same statistics (with a mirror
    /// loss; empty without one).
    pub mirrored: Vec<f32>,
    /// The Gaussian's draws before clipping into the box (`rows x act_dim`):
    /// the log-probabilities are of these, as CleanRL's.
    pub actions: Vec<f32>,
    /// Log-probability of each draw under the rollout's policy.
    pub log_probs: Vec<f32>,
    /// The critic's value of each observation.
    pub values: Vec<f32>,
    /// Normalised, clipped rewards, plus `gamma * V(final observation)` on
    /// a truncated step.
    pub rewards: Vec<f32>,
    /// Whether the step ended its episode.
    pub dones: Vec<bool>,
    /// GAE(γ, λ) advantages.
    pub advantages: Vec<f32>,
    /// `advantages + values`: the critic's targets.
    pub returns: Vec<f32>,
}

impl Rollout {
    /// An empty buffer for `num_envs` environments.
    pub fn new(num_envs: usize) -> Self {
        Self {
            num_envs,
            ..Self::default()
        }
    }

    /// Rows held.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Advantages and returns by GAE (Schulman et al. 2016), backwards in
    /// time: `δ_t = r_t + γ V(s_{t+1}) (1 - done_t) - V(s_t)`,
    /// `A_t = δ_t + γ λ (1 - done_t) A_{t+1}`. `next_values` are the values
    /// of the observations after the last step. A truncated step's `r_t`
    /// already holds its bootstrap, so `done_t` cuts both kinds of end.
    pub fn compute_gae(&mut self, next_values: &[f32], gamma: f32, lambda: f32) {
        let (n, rows) = (self.num_envs, self.len());
        self.advantages = vec![0.0; rows];
        for (i, &last_value) in next_values.iter().enumerate().take(n) {
            let mut advantage = 0.0;
            let mut next_value = last_value;
            for row in (i..rows).step_by(n).rev() {
                let live = if self.dones[row] { 0.0 } else { 1.0 };
                let delta = self.rewards[row] + gamma * next_value * live - self.values[row];
                advantage = delta + gamma * lambda * live * advantage;
                self.advantages[row] = advantage;
                next_value = self.values[row];
            }
        }
        self.returns = self
            .advantages
            .iter()
            .zip(&self.values)
            .map(|(a, v)| a + v)
            .collect();
    }

    /// `1 - Var(returns - values) / Var(returns)`: how much of the returns
    /// the critic explains (NaN when the returns do not vary).
    pub fn explained_variance(&self) -> f64 {
        let var = |x: &mut dyn Iterator<Item = f64>| {
            let xs: Vec<f64> = x.collect();
            let mean = xs.iter().sum::<f64>() / xs.len() as f64;
            xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64
        };
        let pairs = || self.returns.iter().zip(&self.values);
        let residual = var(&mut pairs().map(|(r, v)| f64::from(r - v)));
        let total = var(&mut self.returns.iter().map(|&r| f64::from(r)));
        if total == 0.0 {
            f64::NAN
        } else {
            1.0 - residual / total
        }
    }
}

/// Gymnasium's `NormalizeReward` over all environments (as its vector form):
/// each environment's discounted return `R ← γ R + r` is folded into one
/// running variance, and rewards are divided by its root, then clipped.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct RewardNormalizer {
    /// Each environment's discounted return so far (raw reward units).
    pub returns: Vec<f64>,
    /// The running variance of those returns.
    pub stats: ObsNormalizer,
}

impl RewardNormalizer {
    /// A normaliser for `num_envs` environments that has seen nothing.
    pub fn new(num_envs: usize) -> Self {
        Self {
            returns: vec![0.0; num_envs],
            stats: ObsNormalizer::new(1),
        }
    }

    /// One step's rewards (one per environment) scaled and clipped to
    /// `±clip`; an episode's end restarts its environment's return after
    /// (gym 0.2x's order, which CleanRL ran).
    pub fn normalize(
        &mut self,
        rewards: &[f32],
        dones: &[bool],
        gamma: f32,
        clip: f32,
    ) -> Vec<f32> {
        for (ret, &r) in self.returns.iter_mut().zip(rewards) {
            *ret = *ret * f64::from(gamma) + f64::from(r);
        }
        let batch: Vec<f32> = self.returns.iter().map(|&r| r as f32).collect();
        self.stats.update(&batch);
        let scale = (self.stats.var[0] + 1e-8).sqrt();
        for (ret, &done) in self.returns.iter_mut().zip(dones) {
            if done {
                *ret = 0.0;
            }
        }
        rewards
            .iter()
            .map(|&r| ((f64::from(r) / scale) as f32).clamp(-clip, clip))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two environments, three steps; the first terminates at step 1, so its
    /// advantage at step 0 sees only its own reward's step.
    #[test]
    fn gae_matches_the_formula_and_stops_at_an_episode_end() {
        let mut r = Rollout::new(2);
        r.values = vec![1.0, 2.0, 0.5, 1.5, 0.25, 1.0];
        r.rewards = vec![1.0, 0.0, 2.0, 1.0, 0.0, 0.5];
        r.dones = vec![false, false, true, false, false, false];
        let (g, l) = (0.9f32, 0.8f32);
        r.compute_gae(&[3.0, 4.0], g, l);
        // Environment 0: rows 0, 2, 4.
        let d4 = 0.0 + g * 3.0 - 0.25;
        let d2 = 2.0 - 0.5; // done: no bootstrap, no carry
        let d0 = 1.0 + g * 0.5 - 1.0;
        let expected0 = [d0 + g * l * d2, d2, d4];
        for (k, row) in [0, 2, 4].into_iter().enumerate() {
            assert!((r.advantages[row] - expected0[k]).abs() < 1e-6, "row {row}");
        }
        // Environment 1: rows 1, 3, 5, no end.
        let d5 = 0.5 + g * 4.0 - 1.0;
        let d3 = 1.0 + g * 1.0 - 1.5;
        let d1 = 0.0 + g * 1.5 - 2.0;
        let a3 = d3 + g * l * d5;
        assert!((r.advantages[1] - (d1 + g * l * a3)).abs() < 1e-6);
        assert!((r.returns[5] - (d5 + 1.0)).abs() < 1e-6);
    }

    #[test]
    fn constant_rewards_are_scaled_by_the_return_spread_and_clipped() {
        let mut norm = RewardNormalizer::new(2);
        let mut last = Vec::new();
        for _ in 0..500 {
            last = norm.normalize(&[1.0, -1.0], &[false, false], 0.9, 10.0);
        }
        // Returns approach ±10, so their spread is about 10.
        assert!(
            (last[0] - 0.1).abs() < 0.02 && (last[1] + 0.1).abs() < 0.02,
            "{last:?}"
        );
        let mut fresh = RewardNormalizer::new(1);
        assert_eq!(fresh.normalize(&[1e6], &[true], 0.99, 10.0), vec![10.0]);
        assert_eq!(fresh.returns, vec![0.0]);
    }
}
