//! MLP configuration: layer sizes, activations, initialisation.

use serde::{Deserialize, Serialize};

use super::Activation;
use crate::NnError;

/// One dense layer: `units` outputs followed by `activation`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayerConfig {
    /// Number of outputs (neurons) of the layer.
    pub units: usize,
    /// Activation after the affine map.
    pub activation: Activation,
}

/// How weights are drawn; biases always start at 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Init {
    /// Keras' default (`glorot_uniform`, the paper's library): weights
    /// uniform in `±sqrt(6 / (fan_in + fan_out))` (Glorot and Bengio 2010).
    GlorotUniform,
    /// PyTorch's `nn.Linear` default: weights uniform in `±1 / sqrt(fan_in)`.
    TorchDefault,
}

/// A multi-layer perceptron: `inputs` values through dense `layers`.
///
/// Shapes (row-major, batch first): input `B x inputs`, layer `l` weight
/// `in_l x units_l`, bias `units_l`, output `B x units_last`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MlpConfig {
    /// Number of inputs (the observation size).
    pub inputs: usize,
    /// The layers, input side first; the last one is the output layer.
    pub layers: Vec<LayerConfig>,
    /// Weight initialisation.
    pub init: Init,
}

impl MlpConfig {
    /// An MLP from its input size, `(units, activation)` per layer, and init.
    pub fn new(inputs: usize, layers: &[(usize, Activation)], init: Init) -> Self {
        let layers = layers
            .iter()
            .map(|&(units, activation)| LayerConfig { units, activation })
            .collect();
        Self {
            inputs,
            layers,
            init,
        }
    }

    /// The paper's level-1 (pose) Q-network: 4-165(tanh)-120(tanh)-20(linear).
    pub fn paper_pose() -> Self {
        use Activation::*;
        Self::new(
            4,
            &[(165, Tanh), (120, Tanh), (20, Linear)],
            Init::GlorotUniform,
        )
    }

    /// The paper's level-2 (walk) Q-network: 11-150(tanh)-120(tanh)-12(ReLU),
    /// with the ReLU output as printed (it cannot represent negative Q-values).
    pub fn paper_walk() -> Self {
        use Activation::*;
        Self::new(
            11,
            &[(150, Tanh), (120, Tanh), (12, Relu)],
            Init::GlorotUniform,
        )
    }

    /// The paper's fall module: 10-12(ReLU)-8(sigmoid)-1(sigmoid).
    pub fn paper_fall() -> Self {
        use Activation::*;
        Self::new(
            10,
            &[(12, Relu), (8, Sigmoid), (1, Sigmoid)],
            Init::GlorotUniform,
        )
    }

    /// Number of outputs (units of the last layer; 0 if there is no layer).
    pub fn outputs(&self) -> usize {
        self.layers.last().map_or(0, |l| l.units)
    }

    /// `(fan_in, fan_out)` of each layer.
    pub fn shapes(&self) -> Vec<(usize, usize)> {
        let ins = std::iter::once(self.inputs).chain(self.layers.iter().map(|l| l.units));
        ins.zip(self.layers.iter().map(|l| l.units)).collect()
    }

    /// Total number of parameters (weights and biases).
    ///
    /// ```
    /// let c = gait_learn::nn::MlpConfig::paper_pose();
    /// assert_eq!(c.n_params(), 4 * 165 + 165 + 165 * 120 + 120 + 120 * 20 + 20);
    /// ```
    pub fn n_params(&self) -> usize {
        self.shapes().iter().map(|(i, o)| i * o + o).sum()
    }

    /// Checks that there is at least one layer and no size is 0.
    pub fn validate(&self) -> Result<(), NnError> {
        if self.inputs == 0 || self.layers.is_empty() {
            return Err(NnError::BadConfig(format!(
                "an MLP needs inputs > 0 and at least one layer, got inputs = {} and {} layers",
                self.inputs,
                self.layers.len()
            )));
        }
        if let Some(i) = self.layers.iter().position(|l| l.units == 0) {
            return Err(NnError::BadConfig(format!("layer {i} has 0 units")));
        }
        Ok(())
    }
}
