//! Optimisers over a flat parameter vector: Adam and RMSprop.

use serde::{Deserialize, Serialize};

/// Which optimiser, with its hyper-parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum OptimizerConfig {
    /// Adam (Kingma and Ba 2015) with bias correction, as in PyTorch.
    Adam {
        /// Step size (dimensionless); PyTorch's and Keras' default 1e-3.
        learning_rate: f32,
        /// Decay of the first moment; default 0.9.
        beta1: f32,
        /// Decay of the second moment; default 0.999.
        beta2: f32,
        /// Added to the root of the second moment; default 1e-8.
        epsilon: f32,
    },
    /// RMSprop (Tieleman and Hinton 2012), as in Keras 2.
    RmsProp {
        /// Step size (dimensionless); Keras' default 1e-3.
        learning_rate: f32,
        /// Decay of the mean square; Keras' default 0.9.
        rho: f32,
        /// Added to the root of the mean square; Keras' default 1e-7.
        epsilon: f32,
    },
}

impl OptimizerConfig {
    /// Adam with PyTorch's defaults and the given learning rate.
    pub fn adam(learning_rate: f32) -> Self {
        Self::Adam {
            learning_rate,
            beta1: 0.9,
            beta2: 0.999,
            epsilon: 1e-8,
        }
    }

    /// RMSprop with Keras' defaults and the given learning rate.
    pub fn rms_prop(learning_rate: f32) -> Self {
        Self::RmsProp {
            learning_rate,
            rho: 0.9,
            epsilon: 1e-7,
        }
    }

    /// The learning rate.
    pub fn learning_rate(&self) -> f32 {
        match *self {
            Self::Adam { learning_rate, .. } | Self::RmsProp { learning_rate, .. } => learning_rate,
        }
    }
}

/// An optimiser with its state (moments and step count), which a checkpoint
/// saves so that a resumed run continues exactly.
#[derive(Debug, Clone, PartialEq)]
pub struct Optimizer {
    /// The hyper-parameters.
    pub config: OptimizerConfig,
    /// First moment (Adam) per parameter; empty for RMSprop.
    pub m: Vec<f32>,
    /// Second moment (Adam) or mean square (RMSprop) per parameter.
    pub v: Vec<f32>,
    /// Steps taken.
    pub t: u64,
}

impl Optimizer {
    /// A fresh optimiser for `n_params` parameters.
    pub fn new(config: OptimizerConfig, n_params: usize) -> Self {
        let m = match config {
            OptimizerConfig::Adam { .. } => vec![0.0; n_params],
            OptimizerConfig::RmsProp { .. } => Vec::new(),
        };
        Self {
            config,
            m,
            v: vec![0.0; n_params],
            t: 0,
        }
    }

    /// One update of `params` from `grads` (a descent step).
    ///
    /// ```
    /// use gait_learn::nn::{Optimizer, OptimizerConfig};
    /// // Adam's first step moves every parameter by about the learning rate.
    /// let mut opt = Optimizer::new(OptimizerConfig::adam(0.1), 2);
    /// let mut p = vec![1.0, 1.0];
    /// opt.step(&mut p, &[3.0, -0.5]);
    /// assert!((p[0] - 0.9).abs() < 1e-6 && (p[1] - 1.1).abs() < 1e-6);
    /// ```
    pub fn step(&mut self, params: &mut [f32], grads: &[f32]) {
        assert_eq!(
            params.len(),
            self.v.len(),
            "optimiser built for another size"
        );
        assert_eq!(
            grads.len(),
            params.len(),
            "grads and params differ in length"
        );
        self.t += 1;
        match self.config {
            OptimizerConfig::Adam {
                learning_rate,
                beta1,
                beta2,
                epsilon,
            } => {
                let t = self.t as i32;
                let c1 = 1.0 - beta1.powi(t);
                // PyTorch's form: denominator sqrt(v) / sqrt(1 - beta2^t) + eps,
                // with the division by the constant as a multiplication (one
                // division per parameter is the loop's cost).
                let inv_sqrt_c2 = 1.0 / (1.0 - beta2.powi(t)).sqrt();
                let step = learning_rate / c1;
                let state = self.m.iter_mut().zip(self.v.iter_mut());
                for ((p, g), (m, v)) in params.iter_mut().zip(grads).zip(state) {
                    *m = beta1 * *m + (1.0 - beta1) * g;
                    *v = beta2 * *v + (1.0 - beta2) * g * g;
                    *p -= step * *m / (v.sqrt() * inv_sqrt_c2 + epsilon);
                }
            }
            OptimizerConfig::RmsProp {
                learning_rate,
                rho,
                epsilon,
            } => {
                for ((p, g), v) in params.iter_mut().zip(grads).zip(self.v.iter_mut()) {
                    *v = rho * *v + (1.0 - rho) * g * g;
                    *p -= learning_rate * g / (v.sqrt() + epsilon);
                }
            }
        }
    }
}

/// Scales `grads` so that their global L2 norm is at most `max_norm`, as
/// PyTorch's `clip_grad_norm_`; returns the norm before clipping.
///
/// ```
/// let mut g = vec![3.0, 4.0];
/// assert_eq!(gait_learn::nn::clip_grad_norm(&mut g, 1.0), 5.0);
/// assert!((g[0] - 0.6).abs() < 1e-6 && (g[1] - 0.8).abs() < 1e-6);
/// ```
pub fn clip_grad_norm(grads: &mut [f32], max_norm: f32) -> f32 {
    let norm = grads.iter().map(|g| g * g).sum::<f32>().sqrt();
    if norm > max_norm {
        let scale = max_norm / (norm + 1e-6);
        grads.iter_mut().for_each(|g| *g *= scale);
    }
    norm
}
