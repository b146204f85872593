//! The hand-written MLP: forward and backward passes on `matrixmultiply`.
//!
//! Why by hand: measured on the project's 2-core dev machine, one core, one
//! DQN step (forward on 30 next states, forward and backward on 30 states, one
//! Adam step) on the 4-165-120-20 net takes about 860 us in PyTorch and 840 us
//! in candle, but 105-110 us as a plain f32 MLP on a GEMM crate with a fast
//! tanh; single-state action selection takes 31 us in PyTorch and 3 us here.
//! At these sizes framework overhead, not arithmetic, dominates.

use rand::Rng;

use super::gemm::{Mat, gemm};
use super::{Init, MlpConfig, Network};
use crate::NnError;

/// A dense MLP with all parameters in one flat vector.
///
/// Layout of the parameters, layer after layer: the weight `in x out`
/// (row-major), then the bias `out`. One flat vector makes the optimiser,
/// gradient clipping, target-network copies and checkpoints one loop each.
#[derive(Debug, Clone, PartialEq)]
pub struct Mlp {
    config: MlpConfig,
    params: Vec<f32>,
    /// `(weight offset, bias offset, fan_in, fan_out)` per layer.
    layout: Vec<(usize, usize, usize, usize)>,
}

/// The activations of a forward pass, kept for the backward pass; reuse one
/// tape across calls so that the hot loop allocates nothing.
#[derive(Debug, Clone, Default)]
pub struct Tape {
    batch: usize,
    outputs: Vec<Vec<f32>>,
    delta: Vec<f32>,
    delta_prev: Vec<f32>,
}

impl Tape {
    /// An empty tape.
    pub fn new() -> Self {
        Self::default()
    }

    /// Keeps only the first `rows` rows of the last forward pass for the
    /// backward pass (row-major, so they are a prefix of every layer). This
    /// lets one forward pass serve two batches, e.g. states and next states,
    /// with gradients through the first one only.
    pub fn keep_rows(&mut self, rows: usize) {
        assert!(
            rows <= self.batch,
            "keep_rows({rows}) after a forward pass of {} rows",
            self.batch
        );
        self.batch = rows;
    }
}

impl Mlp {
    /// A freshly initialised MLP (biases 0, weights after `config.init`).
    pub fn new(config: MlpConfig, rng: &mut impl Rng) -> Result<Self, NnError> {
        let mut mlp = Self::zeros(config)?;
        for &(w, _, fan_in, fan_out) in &mlp.layout.clone() {
            let bound = match mlp.config.init {
                Init::GlorotUniform => (6.0 / (fan_in + fan_out) as f32).sqrt(),
                Init::TorchDefault => 1.0 / (fan_in as f32).sqrt(),
            };
            for p in &mut mlp.params[w..w + fan_in * fan_out] {
                *p = rng.random_range(-bound..bound);
            }
        }
        Ok(mlp)
    }

    /// An MLP from a configuration and its flat parameters.
    pub fn from_params(config: MlpConfig, params: Vec<f32>) -> Result<Self, NnError> {
        let mut mlp = Self::zeros(config)?;
        if params.len() != mlp.params.len() {
            return Err(NnError::ParamCount {
                expected: mlp.params.len(),
                found: params.len(),
            });
        }
        mlp.params = params;
        Ok(mlp)
    }

    fn zeros(config: MlpConfig) -> Result<Self, NnError> {
        config.validate()?;
        let mut layout = Vec::new();
        let mut offset = 0;
        for (fan_in, fan_out) in config.shapes() {
            layout.push((offset, offset + fan_in * fan_out, fan_in, fan_out));
            offset += fan_in * fan_out + fan_out;
        }
        Ok(Self {
            params: vec![0.0; offset],
            config,
            layout,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &MlpConfig {
        &self.config
    }

    /// The weight (`in x out`, row-major) and bias of layer `l`.
    pub fn layer(&self, l: usize) -> (&[f32], &[f32]) {
        let (w, b, i, o) = self.layout[l];
        (&self.params[w..w + i * o], &self.params[b..b + o])
    }

    /// This network for `map.len()` inputs: input `i` feeds the first layer as
    /// this network's input `map[i]` did, or not at all (a zero row) for none.
    /// Refused when `map` names an input this network does not have.
    ///
    /// ```
    /// use gait_learn::nn::{Activation, Init, Mlp, MlpConfig};
    /// use rand::SeedableRng;
    /// let layers = [(4, Activation::Tanh), (2, Activation::Linear)];
    /// let config = MlpConfig::new(2, &layers, Init::GlorotUniform);
    /// let net = Mlp::new(config, &mut rand_chacha::ChaCha8Rng::seed_from_u64(1)).unwrap();
    /// let wider = net.with_inputs_from(&[Some(0), None, Some(1)]).unwrap();
    /// assert_eq!(wider.predict(&[0.3, 5.0, -0.7]), net.predict(&[0.3, -0.7]));
    /// ```
    pub fn with_inputs_from(&self, map: &[Option<usize>]) -> Result<Mlp, NnError> {
        let inputs = self.config.inputs;
        if let Some(&bad) = map.iter().flatten().find(|&&k| k >= inputs) {
            return Err(NnError::BadConfig(format!(
                "input {bad} mapped, but the network has {inputs} inputs"
            )));
        }
        let mut config = self.config.clone();
        config.inputs = map.len();
        let mut out = Mlp::zeros(config)?;
        let (_, _, _, fan_out) = self.layout[0];
        let (w_old, _) = self.layer(0);
        let (w, b, ..) = out.layout[0];
        for (i, k) in map.iter().enumerate() {
            if let Some(k) = k {
                out.params[w + i * fan_out..w + (i + 1) * fan_out]
                    .copy_from_slice(&w_old[k * fan_out..(k + 1) * fan_out]);
            }
        }
        // The first bias and every later layer as they are.
        let (_, b_old, ..) = self.layout[0];
        out.params[b..].copy_from_slice(&self.params[b_old..]);
        Ok(out)
    }

    /// The same network fed its inputs through a signed permutation: the returned
    /// network's output for `x` is this one's for `y`, `y[i] = sign_i * x[k_i]` with
    /// `map[i] = (k_i, sign_i)`. Only the first layer's weights move (row `k_i` of
    /// the new one is `sign_i` times row `i`), so it is exact up to the order in which a sum adds its terms. A policy of the
    /// robot's mirror image is made so from a policy that sees the world mirrored.
    /// Refused unless `map` takes each input exactly once.
    ///
    /// ```
    /// use gait_learn::nn::{Activation, Init, Mlp, MlpConfig};
    /// use rand::SeedableRng;
    /// let layers = [(4, Activation::Tanh), (2, Activation::Linear)];
    /// let config = MlpConfig::new(3, &layers, Init::GlorotUniform);
    /// let net = Mlp::new(config, &mut rand_chacha::ChaCha8Rng::seed_from_u64(1)).unwrap();
    /// let map = [(2, 1.0), (0, -1.0), (1, 1.0)];
    /// let mapped = net.with_inputs_mapped(&map).unwrap();
    /// let x = [0.3, -0.7, 1.1];
    /// assert_eq!(mapped.predict(&x), net.predict(&[x[2], -x[0], x[1]]));
    /// assert!(net.with_inputs_mapped(&[(0, 1.0), (0, 1.0), (1, 1.0)]).is_err());
    /// ```
    pub fn with_inputs_mapped(&self, map: &[(usize, f32)]) -> Result<Mlp, NnError> {
        let (w, _, fan_in, fan_out) = self.layout[0];
        let mut seen = vec![false; fan_in];
        let permutation = map.len() == fan_in
            && map.iter().all(|&(k, sign)| {
                k < fan_in && !std::mem::replace(&mut seen[k], true) && sign.abs() == 1.0
            });
        if !permutation {
            return Err(NnError::BadConfig(format!(
                "an input map of {fan_in} inputs must take each once with a sign of +-1, \
                 got {map:?}"
            )));
        }
        let mut out = self.clone();
        for (i, &(k, sign)) in map.iter().enumerate() {
            for o in 0..fan_out {
                out.params[w + k * fan_out + o] = sign * self.params[w + i * fan_out + o];
            }
        }
        Ok(out)
    }

    /// The output of a single input (allocates; see [`Network::forward`] for
    /// the allocation-free batched form).
    pub fn predict(&self, input: &[f32]) -> Vec<f32> {
        let mut tape = Tape::new();
        self.forward(input, 1, &mut tape).to_vec()
    }
}

/// `y = x · w + b` for a batch; batch 1 uses a row-by-row loop because GEMM
/// packing costs more than the product for a single row.
fn dense(x: &[f32], batch: usize, w: &[f32], b: &[f32], fan_in: usize, y: &mut [f32]) {
    let fan_out = b.len();
    for row in y.chunks_exact_mut(fan_out) {
        row.copy_from_slice(b);
    }
    if batch == 1 {
        for (xi, wi) in x.iter().zip(w.chunks_exact(fan_out)) {
            y.iter_mut().zip(wi).for_each(|(yj, wij)| *yj += xi * wij);
        }
    } else {
        gemm(
            Mat::new(x, batch, fan_in),
            Mat::new(w, fan_in, fan_out),
            1.0,
            y,
        );
    }
}

impl Network for Mlp {
    fn n_inputs(&self) -> usize {
        self.config.inputs
    }

    fn n_outputs(&self) -> usize {
        self.config.outputs()
    }

    fn params(&self) -> &[f32] {
        &self.params
    }

    fn params_mut(&mut self) -> &mut [f32] {
        &mut self.params
    }

    fn forward<'t>(&self, input: &[f32], batch: usize, tape: &'t mut Tape) -> &'t [f32] {
        assert_eq!(
            input.len(),
            batch * self.config.inputs,
            "input is not batch x inputs"
        );
        tape.batch = batch;
        tape.outputs.resize_with(self.layout.len(), Vec::new);
        for (l, &(w, b, fan_in, fan_out)) in self.layout.iter().enumerate() {
            let (before, rest) = tape.outputs.split_at_mut(l);
            let x = if l == 0 { input } else { &before[l - 1] };
            let y = &mut rest[0];
            y.resize(batch * fan_out, 0.0);
            let params = &self.params;
            dense(x, batch, &params[w..b], &params[b..b + fan_out], fan_in, y);
            self.config.layers[l].activation.apply(y);
        }
        tape.outputs.last().map(Vec::as_slice).unwrap_or(&[])
    }

    fn backward(&self, input: &[f32], tape: &mut Tape, d_output: &[f32], grads: &mut [f32]) {
        let batch = tape.batch;
        assert_eq!(grads.len(), self.params.len(), "grads is not n_params long");
        assert_eq!(
            d_output.len(),
            batch * self.config.outputs(),
            "d_output's length"
        );
        tape.delta.clear();
        tape.delta.extend_from_slice(d_output);
        for (l, &(w, b, fan_in, fan_out)) in self.layout.iter().enumerate().rev() {
            // delta = dL/dy ⊙ f'(y): the gradient at the pre-activation.
            let y = &tape.outputs[l][..batch * fan_out];
            self.config.layers[l]
                .activation
                .backprop(y, &mut tape.delta);
            let x = if l == 0 {
                input
            } else {
                &tape.outputs[l - 1][..batch * fan_in]
            };
            let delta = Mat::new(&tape.delta, batch, fan_out);
            // dW = x^T · delta, db = column sums of delta.
            gemm(Mat::new(x, batch, fan_in).t(), delta, 0.0, &mut grads[w..b]);
            let db = &mut grads[b..b + fan_out];
            db.fill(0.0);
            for row in tape.delta.chunks_exact(fan_out) {
                db.iter_mut().zip(row).for_each(|(g, d)| *g += d);
            }
            if l > 0 {
                // dL/dx = delta · W^T, the next layer down's dL/dy.
                tape.delta_prev.resize(batch * fan_in, 0.0);
                let weight = Mat::new(&self.params[w..b], fan_in, fan_out).t();
                gemm(delta, weight, 0.0, &mut tape.delta_prev);
                std::mem::swap(&mut tape.delta, &mut tape.delta_prev);
            }
        }
    }
}
