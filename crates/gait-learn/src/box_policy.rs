//! The policy of a box action space, whatever learned it: a network from the
//! normalised observation to the action, clipped into the box.
//!
//! One file holds all it needs to act (`gaitlab-box-policy-1`): the network's
//! layers (`policy.layers.{l}.weight`, `in x out`; `.bias`), the observation
//! normaliser (`obs_mean`, `obs_std`, one per observation component, and the
//! clip `obs_clip` in the metadata) and the action box (`action_low`,
//! `action_high`). The action for an observation `o` is
//! `clip(net(clip((o - obs_mean) / obs_std, ±obs_clip)), action_low, action_high)`.
//! [`BoxPolicy::save_onnx`] writes that whole formula as one ONNX graph.

use std::path::Path;

use crate::NnError;
use crate::nn::io::{read_mlp, write_mlp};
use crate::nn::{Mlp, MlpConfig, Network, Tape};
use crate::store::{TensorReader, TensorWriter, write_atomic};

/// The format tag of a box policy's file.
pub const BOX_POLICY_FORMAT: &str = "gaitlab-box-policy-1";

/// Running mean and variance of observations (Chan et al.'s parallel
/// update, in `f64`), as Gymnasium's `NormalizeObservation` keeps them.
#[derive(Debug, Clone, PartialEq)]
pub struct ObsNormalizer {
    /// Mean of each component.
    pub mean: Vec<f64>,
    /// Variance of each component.
    pub var: Vec<f64>,
    /// Observations seen (fractional: the first update counts a pseudo-count
    /// of 1e-4, as Gymnasium's).
    pub count: f64,
}

impl ObsNormalizer {
    /// A normaliser of `dim` components that has seen nothing (mean 0, variance 1).
    pub fn new(dim: usize) -> Self {
        Self {
            mean: vec![0.0; dim],
            var: vec![1.0; dim],
            count: 1e-4,
        }
    }

    /// Folds a batch of observations (`rows x dim`, row-major) into the mean
    /// and variance.
    pub fn update(&mut self, batch: &[f32]) {
        let dim = self.mean.len();
        let rows = batch.len() / dim;
        if rows == 0 {
            return;
        }
        let n = rows as f64;
        for j in 0..dim {
            let column = batch.iter().skip(j).step_by(dim).map(|&x| f64::from(x));
            let batch_mean = column.clone().sum::<f64>() / n;
            let batch_var = column.map(|x| (x - batch_mean).powi(2)).sum::<f64>() / n;
            let delta = batch_mean - self.mean[j];
            let total = self.count + n;
            self.mean[j] += delta * n / total;
            let m2 =
                self.var[j] * self.count + batch_var * n + delta * delta * self.count * n / total;
            self.var[j] = m2 / total;
        }
        self.count += n;
    }

    /// The standard deviation of each component, as a policy stores it
    /// (`sqrt(var + 1e-8)`).
    pub fn std(&self) -> Vec<f32> {
        self.var.iter().map(|v| (v + 1e-8).sqrt() as f32).collect()
    }

    /// The means as `f32`.
    pub fn mean_f32(&self) -> Vec<f32> {
        self.mean.iter().map(|&m| m as f32).collect()
    }
}

/// Observations are clipped to ± this many standard deviations after
/// normalisation (Gymnasium's `NormalizeObservation` wrapper as CleanRL uses it).
pub const OBS_CLIP: f32 = 10.0;

/// A deterministic policy for a box action space (see the module doc).
#[derive(Debug, Clone)]
pub struct BoxPolicy {
    network: Mlp,
    obs_mean: Vec<f32>,
    obs_std: Vec<f32>,
    action_low: Vec<f32>,
    action_high: Vec<f32>,
    input: Vec<f32>,
    tape: Tape,
}

impl BoxPolicy {
    /// A policy of `network` with the observation normaliser `(mean, std)` and
    /// the action box `(low, high)`. Panics when the lengths do not fit the
    /// network, a programming error of the learner that builds it.
    pub fn new(network: Mlp, obs: (Vec<f32>, Vec<f32>), action: (Vec<f32>, Vec<f32>)) -> Self {
        assert_eq!(obs.0.len(), network.n_inputs(), "obs_mean's length");
        assert_eq!(obs.1.len(), network.n_inputs(), "obs_std's length");
        assert_eq!(action.0.len(), network.n_outputs(), "action_low's length");
        assert_eq!(action.1.len(), network.n_outputs(), "action_high's length");
        Self {
            network,
            obs_mean: obs.0,
            obs_std: obs.1,
            action_low: action.0,
            action_high: action.1,
            input: Vec::new(),
            tape: Tape::new(),
        }
    }

    /// The network (normalised observation in, unclipped action out).
    pub fn network(&self) -> &Mlp {
        &self.network
    }

    /// The observation normaliser's mean and standard deviation.
    pub fn obs_normalizer(&self) -> (&[f32], &[f32]) {
        (&self.obs_mean, &self.obs_std)
    }

    /// The action box's bounds.
    pub fn action_bounds(&self) -> (&[f32], &[f32]) {
        (&self.action_low, &self.action_high)
    }

    /// The observation as the network sees it: normalised and clipped.
    pub fn normalise_into(mean: &[f32], std: &[f32], observation: &[f32], out: &mut Vec<f32>) {
        out.clear();
        out.extend(
            observation
                .iter()
                .zip(mean.iter().zip(std))
                .map(|(&o, (&m, &s))| ((o - m) / s).clamp(-OBS_CLIP, OBS_CLIP)),
        );
    }

    /// The action for `observation`, inside the box.
    pub fn act(&mut self, observation: &[f32]) -> Vec<f32> {
        Self::normalise_into(&self.obs_mean, &self.obs_std, observation, &mut self.input);
        let out = self.network.forward(&self.input, 1, &mut self.tape);
        out.iter()
            .zip(self.action_low.iter().zip(&self.action_high))
            .map(|(&a, (&l, &h))| {
                if a.is_nan() {
                    0.5 * (l + h)
                } else {
                    a.clamp(l, h)
                }
            })
            .collect()
    }

    /// Saves the policy to `path` atomically (see the module doc for the format).
    pub fn save(&self, path: &Path) -> Result<(), NnError> {
        let mut w = TensorWriter::default();
        write_mlp(&mut w, "policy.", &self.network);
        let n = self.obs_mean.len();
        let m = self.action_low.len();
        w.f32("obs_mean", &[n], &self.obs_mean)
            .f32("obs_std", &[n], &self.obs_std)
            .f32("action_low", &[m], &self.action_low)
            .f32("action_high", &[m], &self.action_high)
            .meta("format", BOX_POLICY_FORMAT)
            .meta("obs_clip", OBS_CLIP.to_string())
            .meta(
                "network",
                serde_json::to_string(self.network.config()).expect("an MlpConfig serialises"),
            );
        let bytes = w.to_bytes().map_err(|what| NnError::Mismatch {
            file: path.into(),
            what,
        })?;
        write_atomic(path, &bytes).map_err(|source| NnError::Io {
            file: path.into(),
            source,
        })
    }

    /// Writes [`BoxPolicy::to_onnx`] of the policy to `path`, atomically.
    pub fn save_onnx(&self, path: &Path, doc: &str) -> Result<(), NnError> {
        write_atomic(path, &self.to_onnx(doc)).map_err(|source| NnError::Io {
            file: path.into(),
            source,
        })
    }

    /// Loads a policy saved by [`BoxPolicy::save`]; every mismatch names the
    /// file and what does not fit.
    pub fn load(path: &Path) -> Result<Self, NnError> {
        let bytes = std::fs::read(path).map_err(|source| NnError::Io {
            file: path.into(),
            source,
        })?;
        let mismatch = |what: String| NnError::Mismatch {
            file: path.into(),
            what,
        };
        let r = TensorReader::parse(&bytes).map_err(mismatch)?;
        let format = r.meta("format").map_err(mismatch)?;
        if format != BOX_POLICY_FORMAT {
            return Err(mismatch(format!(
                "format {format:?} is not a box policy ({BOX_POLICY_FORMAT})"
            )));
        }
        let config: MlpConfig = serde_json::from_str(r.meta("network").map_err(mismatch)?)
            .map_err(|e| mismatch(format!("bad network config: {e}")))?;
        config.validate()?;
        let network = read_mlp(&r, "policy.", &config).map_err(mismatch)?;
        let (n, m) = (config.inputs, config.outputs());
        let obs_mean = r.f32("obs_mean", &[n]).map_err(mismatch)?;
        let obs_std = r.f32("obs_std", &[n]).map_err(mismatch)?;
        let low = r.f32("action_low", &[m]).map_err(mismatch)?;
        let high = r.f32("action_high", &[m]).map_err(mismatch)?;
        let finite = |v: &[f32]| v.iter().all(|x| x.is_finite());
        if !finite(network.params()) || !finite(&obs_mean) {
            return Err(mismatch("holds a non-finite weight or mean".into()));
        }
        if obs_std.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(mismatch(
                "obs_std holds a value that is not finite and positive".into(),
            ));
        }
        if low
            .iter()
            .zip(&high)
            .any(|(l, h)| l.is_nan() || h.is_nan() || l > h)
        {
            return Err(mismatch("action_low above action_high".into()));
        }
        Ok(Self::new(network, (obs_mean, obs_std), (low, high)))
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;

    use super::*;
    use crate::nn::{Activation, Init};

    #[test]
    fn the_normaliser_matches_the_batch_statistics() {
        let mut norm = ObsNormalizer::new(2);
        let batch: Vec<f32> = (0..200)
            .map(|i| if i % 2 == 0 { i as f32 } else { 3.0 })
            .collect();
        norm.update(&batch[..100]);
        norm.update(&batch[100..]);
        let xs: Vec<f64> = batch.iter().step_by(2).map(|&x| f64::from(x)).collect();
        let mean = xs.iter().sum::<f64>() / 100.0;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 100.0;
        assert!(
            (norm.mean[0] - mean).abs() < 1e-3,
            "{} vs {mean}",
            norm.mean[0]
        );
        assert!(
            (norm.var[0] - var).abs() / var < 1e-3,
            "{} vs {var}",
            norm.var[0]
        );
        assert!((norm.mean[1] - 3.0).abs() < 1e-5 && norm.var[1] < 1e-3);
    }

    #[test]
    fn a_saved_policy_acts_the_same_after_loading_and_clips_into_its_box() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let config = MlpConfig::new(
            3,
            &[(8, Activation::Tanh), (2, Activation::Linear)],
            Init::TorchDefault,
        );
        let net = Mlp::new(config, &mut rng).unwrap();
        let mut policy = BoxPolicy::new(
            net,
            (vec![0.5, -1.0, 0.0], vec![2.0, 1.0, 0.5]),
            (vec![-0.1, -1.0], vec![0.1, 1.0]),
        );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("policy.safetensors");
        policy.save(&path).unwrap();
        let mut loaded = BoxPolicy::load(&path).unwrap();
        for o in [[0.0, 0.0, 0.0], [100.0, -50.0, 3.0], [1.0, 2.0, -7.0]] {
            let a = policy.act(&o);
            assert_eq!(a, loaded.act(&o));
            assert!(
                (-0.1..=0.1).contains(&a[0]) && (-1.0..=1.0).contains(&a[1]),
                "{a:?}"
            );
        }
        std::fs::write(dir.path().join("bad.safetensors"), b"not a policy").unwrap();
        assert!(BoxPolicy::load(&dir.path().join("bad.safetensors")).is_err());
    }
}
