//! The agent: a Gaussian actor (a network for the mean, a learned
//! state-independent log-std) and a critic, each with its Adam state.
//!
//! Weights start orthogonal (Saxe et al. 2014) as CleanRL's `layer_init`:
//! gain √2 for hidden layers, 0.01 for the actor's output (the first policy is
//! close to a zero mean, so early actions are the Gaussian's noise), 1 for the
//! critic's; biases 0. The draw is PPO's own (Gram-Schmidt on Gaussian
//! vectors), so the network crate's `Init` variants stay as they are.

use rand::Rng;

use super::PpoConfig;
use crate::LearnError;
use crate::nn::{Mlp, MlpConfig, Network, Optimizer, OptimizerConfig};

/// `ln(2π) / 2`, the Gaussian's log-density constant per dimension.
pub(super) const HALF_LN_TAU: f32 = 0.918_938_5;

/// Actor, log-std and critic with their optimisers (all a checkpoint holds of
/// the learning itself).
#[derive(Debug, Clone)]
pub(super) struct Agent {
    /// Normalised observation -> the Gaussian's mean (action units).
    pub actor: Mlp,
    /// The Gaussian's log standard deviation per action component.
    pub log_std: Vec<f32>,
    /// Normalised observation -> the value (normalised-reward units).
    pub critic: Mlp,
    /// Adam over the actor's parameters.
    pub actor_opt: Optimizer,
    /// Adam over `log_std`.
    pub log_std_opt: Optimizer,
    /// Adam over the critic's parameters.
    pub critic_opt: Optimizer,
}

impl Agent {
    /// A fresh agent for `inputs` observation and `outputs` action components.
    pub fn new(
        config: &PpoConfig,
        inputs: usize,
        outputs: usize,
        rng: &mut impl Rng,
    ) -> Result<Self, LearnError> {
        let actor = orthogonal_mlp(config.network(inputs, outputs), 0.01, rng)?;
        let critic = orthogonal_mlp(config.network(inputs, 1), 1.0, rng)?;
        // One learning rate and ε for the three, as CleanRL's single Adam over
        // the agent's parameters: Adam is per parameter, so three states with
        // the same step count are that one optimiser.
        let adam = adam(config, config.learning_rate);
        Ok(Self {
            actor_opt: Optimizer::new(adam, actor.params().len()),
            log_std_opt: Optimizer::new(adam, outputs),
            critic_opt: Optimizer::new(adam, critic.params().len()),
            log_std: vec![config.init_log_std; outputs],
            actor,
            critic,
        })
    }

    /// Sets the three optimisers' learning rate (the annealing schedule).
    pub fn set_learning_rate(&mut self, config: &PpoConfig, learning_rate: f32) {
        for opt in [
            &mut self.actor_opt,
            &mut self.log_std_opt,
            &mut self.critic_opt,
        ] {
            opt.config = adam(config, learning_rate);
        }
    }

    /// The Gaussian's log density of `action` around `mean` (summed over
    /// components).
    pub fn log_prob(&self, mean: &[f32], action: &[f32]) -> f32 {
        let terms = mean.iter().zip(action).zip(&self.log_std);
        terms
            .map(|((&mu, &a), &log_std)| {
                let z = (a - mu) * (-log_std).exp();
                -0.5 * z * z - log_std - HALF_LN_TAU
            })
            .sum()
    }

    /// The Gaussian's entropy (nats; the same for every state).
    pub fn entropy(&self) -> f32 {
        self.log_std.iter().map(|&s| 0.5 + HALF_LN_TAU + s).sum()
    }
}

fn adam(config: &PpoConfig, learning_rate: f32) -> OptimizerConfig {
    OptimizerConfig::Adam {
        learning_rate,
        beta1: 0.9,
        beta2: 0.999,
        epsilon: config.adam_epsilon,
    }
}

/// An MLP with orthogonal weights: gain √2 in hidden layers, `output_gain`
/// in the last; biases 0.
fn orthogonal_mlp(
    config: MlpConfig,
    output_gain: f32,
    rng: &mut impl Rng,
) -> Result<Mlp, LearnError> {
    let shapes = config.shapes();
    let mut params = Vec::with_capacity(config.n_params());
    for (l, &(fan_in, fan_out)) in shapes.iter().enumerate() {
        let gain = if l + 1 == shapes.len() {
            output_gain
        } else {
            std::f32::consts::SQRT_2
        };
        params.extend(orthogonal(fan_in, fan_out, gain, rng));
        params.extend(std::iter::repeat_n(0.0, fan_out));
    }
    Ok(Mlp::from_params(config, params)?)
}

/// A `rows x cols` row-major matrix times `gain` whose rows (when
/// `rows <= cols`) or columns are orthonormal, as PyTorch's `orthogonal_`.
fn orthogonal(rows: usize, cols: usize, gain: f32, rng: &mut impl Rng) -> Vec<f32> {
    let (k, n) = (rows.min(cols), rows.max(cols));
    let mut basis: Vec<Vec<f64>> = Vec::with_capacity(k);
    while basis.len() < k {
        let mut v: Vec<f64> = (0..n).map(|_| f64::from(standard_normal(rng))).collect();
        // Gram-Schmidt twice ("twice is enough", Giraud et al. 2005) keeps
        // the basis orthogonal to rounding.
        for _ in 0..2 {
            for b in &basis {
                let d: f64 = v.iter().zip(b).map(|(x, y)| x * y).sum();
                v.iter_mut().zip(b).for_each(|(x, y)| *x -= d * y);
            }
        }
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 1e-6 {
            basis.push(v.into_iter().map(|x| x / norm).collect());
        }
    }
    let mut w = vec![0.0; rows * cols];
    for r in 0..rows {
        for c in 0..cols {
            let x = if rows <= cols {
                basis[r][c]
            } else {
                basis[c][r]
            };
            w[r * cols + c] = gain * x as f32;
        }
    }
    w
}

/// One standard normal draw (Box-Muller).
pub(super) fn standard_normal(rng: &mut impl Rng) -> f32 {
    let u1: f32 = rng.random::<f32>().max(f32::MIN_POSITIVE);
    let u2: f32 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;

    use super::*;

    #[test]
    fn orthogonal_weights_have_orthonormal_rows_or_columns() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        for (rows, cols) in [(3, 64), (64, 64), (64, 1)] {
            let w = orthogonal(rows, cols, 2.0, &mut rng);
            let (k, along_rows) = (rows.min(cols), rows <= cols);
            let at = |i: usize, j: usize| {
                if along_rows {
                    w[i * cols + j]
                } else {
                    w[j * cols + i]
                }
            };
            for i in 0..k {
                for j in 0..k {
                    let d: f32 = (0..rows.max(cols)).map(|t| at(i, t) * at(j, t)).sum();
                    let expected = if i == j { 4.0 } else { 0.0 };
                    assert!(
                        (d - expected).abs() < 1e-4,
                        "{rows}x{cols}: <{i},{j}> = {d}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_log_density_is_the_gaussians() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let mut agent = Agent::new(&PpoConfig::default(), 3, 2, &mut rng).unwrap();
        agent.log_std = vec![0.5f32.ln(), 0.0];
        // N(0.3; 0.1, 0.5) * N(-1; 0, 1).
        let expected = -0.5 * (0.2f32 / 0.5).powi(2) - 0.5f32.ln() - 0.5 - 2.0 * HALF_LN_TAU;
        assert!((agent.log_prob(&[0.1, 0.0], &[0.3, -1.0]) - expected).abs() < 1e-6);
    }
}
