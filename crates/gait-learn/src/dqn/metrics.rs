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

/// How much of a metrics file a checkpoint had seen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum MetricsSeen {
    /// Its first lines (checkpoints record this: a line count does not depend
    /// on the wall-clock speeds the lines hold, so identical runs write
    /// identical checkpoints).
    Lines(u64),
    /// Its first bytes (checkpoints written before the line count).
    Bytes(u64),
}

/// An append-only JSON-lines writer.
pub(crate) struct Metrics {
    path: PathBuf,
    out: BufWriter<File>,
    lines: u64,
}

impl Metrics {
    /// Opens `dir/metrics.jsonl`, first cutting it to what the checkpoint had
    /// seen, so that lines written after the last checkpoint by a killed run
    /// are not duplicated on resume.
    pub fn open(dir: &Path, seen: MetricsSeen) -> Result<Self, DqnError> {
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
        let text = std::fs::read(&path).map_err(io)?;
        let ends: Vec<usize> = text
            .iter()
            .enumerate()
            .filter(|(_, b)| **b == b'\n')
            .map(|(i, _)| i + 1)
            .collect();
        let keep = match seen {
            MetricsSeen::Lines(n) => match n.checked_sub(1) {
                None => 0,
                Some(last) => ends.get(last as usize).copied().unwrap_or(text.len()),
            },
            MetricsSeen::Bytes(b) => usize::try_from(b).unwrap_or(usize::MAX),
        };
        // Only ever cut: a file shorter than the checkpoint remembers (edited
        // by hand) is continued as it is, never padded.
        if text.len() > keep {
            file.set_len(keep as u64).map_err(io)?;
        }
        let lines = ends
            .iter()
            .take_while(|e| **e <= keep.min(text.len()))
            .count() as u64;
        Ok(Self {
            out: BufWriter::new(file),
            path,
            lines,
        })
    }

    /// Writes one line.
    pub fn line(&mut self, value: &Value) -> Result<(), DqnError> {
        writeln!(self.out, "{value}").map_err(|source| DqnError::Io {
            file: self.path.clone(),
            source,
        })?;
        self.lines += 1;
        Ok(())
    }

    /// Flushes and returns the number of lines the file holds.
    pub fn flush(&mut self) -> Result<u64, DqnError> {
        self.out.flush().map_err(|source| DqnError::Io {
            file: self.path.clone(),
            source,
        })?;
        Ok(self.lines)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_resumed_file_keeps_what_its_checkpoint_saw() {
        let dir = std::env::temp_dir().join(format!("gait-learn-metrics-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let text = "{\"a\":1}\n{\"a\":22}\n{\"a\":333}\n{\"a\":4444}\n";
        let reopen = |seen| {
            std::fs::write(dir.join(METRICS_FILE), text).unwrap();
            let mut m = Metrics::open(&dir, seen).unwrap();
            let lines = m.flush().unwrap();
            (
                lines,
                std::fs::read_to_string(dir.join(METRICS_FILE)).unwrap(),
            )
        };
        assert_eq!(
            reopen(MetricsSeen::Lines(2)),
            (2, "{\"a\":1}\n{\"a\":22}\n".into())
        );
        assert_eq!(reopen(MetricsSeen::Lines(0)), (0, String::new()));
        // A file shorter than the checkpoint saw is continued as it is.
        assert_eq!(reopen(MetricsSeen::Lines(9)), (4, text.into()));
        // Checkpoints from before the line count cut by bytes.
        assert_eq!(reopen(MetricsSeen::Bytes(8)), (1, "{\"a\":1}\n".into()));
        // And lines written after it are counted on.
        let mut m = Metrics::open(&dir, MetricsSeen::Lines(1)).unwrap();
        m.line(&json!({"b": 2})).unwrap();
        assert_eq!(m.flush().unwrap(), 2);
        let _ = std::fs::remove_dir_all(dir);
    }
}
