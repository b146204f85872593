//! The run's metrics file: one JSON object per line.
//!
//! Two kinds of line: `{"kind": "episode", ...}` at the end of each episode
//! (return, length, each reward term) and `{"kind": "train", ...}` every
//! `log_interval` steps (loss, mean Q, epsilon, steps per second, updates).

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde_json::{Map, Value, json};

use super::DqnError;

/// The metrics file name inside a run directory.
pub const METRICS_FILE: &str = "metrics.jsonl";

/// An append-only JSON-lines writer.
pub(crate) struct Metrics {
    path: PathBuf,
    out: BufWriter<File>,
}

impl Metrics {
    /// Opens `dir/metrics.jsonl`, first cutting it to `keep_bytes` (what the
    /// checkpoint had seen), so that lines written after the last checkpoint
    /// by a killed run are not duplicated on resume.
    pub fn open(dir: &Path, keep_bytes: u64) -> Result<Self, DqnError> {
        let path = dir.join(METRICS_FILE);
        let io = |source| DqnError::Io {
            file: path.clone(),
            source,
        };
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(io)?;
        // Only ever cut: a file shorter than the checkpoint remembers (edited
        // by hand) is continued as it is, never padded.
        if file.metadata().map_err(io)?.len() > keep_bytes {
            file.set_len(keep_bytes).map_err(io)?;
        }
        Ok(Self {
            out: BufWriter::new(file),
            path,
        })
    }

    /// Writes one line.
    pub fn line(&mut self, value: &Value) -> Result<(), DqnError> {
        writeln!(self.out, "{value}").map_err(|source| DqnError::Io {
            file: self.path.clone(),
            source,
        })
    }

    /// Flushes and returns the file's length in bytes.
    pub fn flush(&mut self) -> Result<u64, DqnError> {
        let io = |source| DqnError::Io {
            file: self.path.clone(),
            source,
        };
        self.out.flush().map_err(io)?;
        Ok(self.out.get_ref().metadata().map_err(io)?.len())
    }
}

/// An episode line.
pub(crate) fn episode_line(
    step: u64,
    episode: u64,
    ret: f64,
    length: usize,
    terms: &[(String, f64)],
) -> Value {
    let terms: Map<String, Value> = terms.iter().map(|(k, v)| (k.clone(), json!(v))).collect();
    json!({
        "kind": "episode",
        "step": step,
        "episode": episode,
        "return": ret,
        "length": length,
        "reward_terms": terms,
    })
}
