//! One JSON line per iteration in `run_dir/ppo_metrics.jsonl`.
//!
//! Every field but `wall_s` and `steps_per_s` is a function of the seed and
//! the configuration. A resumed run appends again the iterations after its
//! checkpoint; a reader keeps the last line of each iteration.

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::LearnError;

/// The metrics file in a run directory.
pub const PPO_METRICS_FILE: &str = "ppo_metrics.jsonl";

/// What one iteration measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IterationMetrics {
    /// The iteration just finished (0-based).
    pub iteration: u64,
    /// Environment steps after it.
    pub steps: u64,
    /// Seconds since the learner was built or loaded in this process.
    pub wall_s: f64,
    /// Episodes that ended during the iteration.
    pub episodes: usize,
    /// Their mean return (raw reward units; null when none ended).
    pub mean_return: Option<f64>,
    /// Their mean length (steps; null when none ended).
    pub mean_length: Option<f64>,
    /// The clipped surrogate loss, averaged over the minibatches.
    pub policy_loss: f64,
    /// The value loss, averaged over the minibatches.
    pub value_loss: f64,
    /// The Gaussian's entropy after the update (nats).
    pub entropy: f64,
    /// The approximate KL of the last minibatch.
    pub approx_kl: f64,
    /// The share of samples whose ratio was clipped.
    pub clipfrac: f64,
    /// `1 - Var(R - V) / Var(R)` over the batch (null when undefined).
    pub explained_variance: Option<f64>,
    /// The mean of the Gaussian's standard deviations (action units).
    pub mean_std: f64,
    /// The learning rate of this iteration's update.
    pub learning_rate: f32,
    /// Environment steps per wall-clock second this iteration.
    pub steps_per_s: f64,
    /// The mirror loss before `mirror_coef`, averaged over the minibatches
    /// (absent without a mirror loss).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mirror_loss: Option<f64>,
}

/// Appends `metrics` as one line to the metrics file of `run_dir`.
pub(super) fn append(run_dir: &Path, metrics: &IterationMetrics) -> Result<(), LearnError> {
    let path = run_dir.join(PPO_METRICS_FILE);
    let line = serde_json::to_string(metrics).expect("metrics serialise");
    std::fs::create_dir_all(run_dir)
        .and_then(|()| {
            std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&path)
        })
        .and_then(|mut file| writeln!(file, "{line}"))
        .map_err(|e| LearnError::Checkpoint {
            file: path,
            what: format!("cannot append metrics: {e}"),
        })
}
