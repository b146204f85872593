//! Networks: a small [`Network`] trait, the hand-written [`Mlp`] behind it,
//! optimisers, and safetensors weights files.

mod activation;
mod config;
mod gemm;
pub use gemm::Kernel;
pub(crate) mod io;
mod mlp;
mod onnx;
mod optim;

pub use activation::{Activation, fast_sigmoid, fast_tanh};
pub use config::{Init, LayerConfig, MlpConfig};
pub use io::{load_mlp, save_mlp, sidecar_path};
pub use mlp::{Mlp, Tape};
pub use onnx::{save_onnx, to_onnx};
pub use optim::{Optimizer, OptimizerConfig, clip_grad_norm};

/// What the learning code needs from a differentiable function approximator.
///
/// Inputs and outputs are row-major batches (`batch x n_inputs`,
/// `batch x n_outputs`); parameters are one flat vector so that optimisers
/// and checkpoints are independent of the architecture.
pub trait Network {
    /// Values per input row.
    fn n_inputs(&self) -> usize;
    /// Values per output row.
    fn n_outputs(&self) -> usize;
    /// All parameters, flat.
    fn params(&self) -> &[f32];
    /// All parameters, flat and mutable.
    fn params_mut(&mut self) -> &mut [f32];
    /// Forward pass of `batch` rows, keeping on `tape` what `backward` needs;
    /// returns the output (`batch x n_outputs`).
    fn forward<'t>(&self, input: &[f32], batch: usize, tape: &'t mut Tape) -> &'t [f32];
    /// Backward pass after `forward(input, ..)` on the same tape: writes
    /// `dL/dparams` into `grads` (overwriting) from `dL/doutput`.
    fn backward(&self, input: &[f32], tape: &mut Tape, d_output: &[f32], grads: &mut [f32]);
}
