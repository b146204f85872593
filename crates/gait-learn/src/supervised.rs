//! Supervised minibatch training of an MLP (the fall module).

use rand::seq::SliceRandom;

use crate::derive_rng;
use crate::nn::{Mlp, Network, Optimizer, OptimizerConfig, Tape};

/// The loss of a supervised fit, averaged over the batch and the outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SupervisedLoss {
    /// Mean squared error.
    Mse,
    /// Binary cross-entropy on outputs in (0, 1) (a sigmoid output layer);
    /// predictions are clamped to `[1e-7, 1 - 1e-7]` as Keras does.
    BinaryCrossEntropy,
}

/// Hyper-parameters of [`fit`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitConfig {
    /// The loss.
    pub loss: SupervisedLoss,
    /// The optimiser.
    pub optimizer: OptimizerConfig,
    /// Passes over the data (epochs).
    pub epochs: usize,
    /// Samples per minibatch (the last one of an epoch may be smaller).
    pub batch_size: usize,
    /// Root seed of the shuffling (stream `"fit"`).
    pub seed: u64,
}

/// The loss of `outputs` against `targets` and its gradient, averaged over
/// all entries.
///
/// ```
/// use gait_learn::supervised::{SupervisedLoss, loss_and_grad};
/// let mut grad = vec![0.0; 2];
/// let l = loss_and_grad(SupervisedLoss::Mse, &[1.0, 3.0], &[0.0, 3.0], &mut grad);
/// assert_eq!((l, grad), (0.5, vec![1.0, 0.0]));
/// ```
pub fn loss_and_grad(
    loss: SupervisedLoss,
    outputs: &[f32],
    targets: &[f32],
    grad: &mut [f32],
) -> f32 {
    let n = outputs.len() as f32;
    let mut total = 0.0;
    for ((g, &y), &t) in grad.iter_mut().zip(outputs).zip(targets) {
        match loss {
            SupervisedLoss::Mse => {
                total += (y - t) * (y - t);
                *g = 2.0 * (y - t) / n;
            }
            SupervisedLoss::BinaryCrossEntropy => {
                let p = y.clamp(1e-7, 1.0 - 1e-7);
                total -= t * p.ln() + (1.0 - t) * (1.0 - p).ln();
                *g = (p - t) / (p * (1.0 - p)) / n;
            }
        }
    }
    total / n
}

/// Fits `mlp` to `inputs -> targets` (row-major, `samples x n_inputs` and
/// `samples x n_outputs`) by minibatch gradient descent; returns the mean
/// training loss of each epoch.
pub fn fit(mlp: &mut Mlp, inputs: &[f32], targets: &[f32], config: &FitConfig) -> Vec<f32> {
    let (d, k) = (mlp.n_inputs(), mlp.n_outputs());
    let samples = inputs.len() / d;
    assert_eq!(
        inputs.len(),
        samples * d,
        "inputs is not samples x n_inputs"
    );
    assert_eq!(
        targets.len(),
        samples * k,
        "targets is not samples x n_outputs"
    );
    assert!(config.batch_size > 0, "batch_size 0");
    let mut rng = derive_rng(config.seed, "fit");
    let mut optimizer = Optimizer::new(config.optimizer, mlp.params().len());
    let (mut tape, mut grads) = (Tape::new(), vec![0.0; mlp.params().len()]);
    let mut order: Vec<usize> = (0..samples).collect();
    let (mut x, mut t, mut d_out) = (Vec::new(), Vec::new(), Vec::new());
    let mut history = Vec::with_capacity(config.epochs);
    for _ in 0..config.epochs {
        order.shuffle(&mut rng);
        let mut epoch_loss = 0.0;
        for chunk in order.chunks(config.batch_size) {
            x.clear();
            t.clear();
            for &i in chunk {
                x.extend_from_slice(&inputs[i * d..(i + 1) * d]);
                t.extend_from_slice(&targets[i * k..(i + 1) * k]);
            }
            let y = mlp.forward(&x, chunk.len(), &mut tape);
            d_out.resize(y.len(), 0.0);
            let l = loss_and_grad(config.loss, y, &t, &mut d_out);
            epoch_loss += l * chunk.len() as f32;
            mlp.backward(&x, &mut tape, &d_out, &mut grads);
            optimizer.step(mlp.params_mut(), &grads);
        }
        history.push(epoch_loss / samples.max(1) as f32);
    }
    history
}
