//! Checkpoints: the whole agent in one safetensors file, written atomically.
//!
//! Tensors hold every float bit for bit (networks, Adam moments, replay
//! memory, episode sums); the header's metadata holds the configuration, the
//! seed, the counters and the ChaCha stream positions. A file that does not
//! parse, or that belongs to another configuration, seed or environment, is
//! refused with an error naming the file and the difference.

use std::path::Path;

use gait_env::{Discrete, Env};
use rand_chacha::ChaCha8Rng;

use super::agent::{Counters, Dqn, Episode, Window};
use super::metrics::MetricsSeen;
use super::{DqnConfig, DqnError};
use crate::nn::Kernel;
use crate::nn::io::{read_mlp, write_mlp};
use crate::store::{TensorReader, TensorWriter, write_atomic};

/// The checkpoint file name inside a run directory.
pub const CHECKPOINT_FILE: &str = "checkpoint.safetensors";
const FORMAT: &str = "gaitlab-dqn-checkpoint-1";

fn rng_meta(w: &mut TensorWriter, name: &str, rng: &ChaCha8Rng) {
    w.u8(&format!("rng.{name}.seed"), &rng.get_seed());
    w.meta(&format!("rng.{name}.stream"), rng.get_stream().to_string());
    w.meta(
        &format!("rng.{name}.word_pos"),
        rng.get_word_pos().to_string(),
    );
}

fn read_rng(r: &TensorReader<'_>, name: &str) -> Result<ChaCha8Rng, String> {
    use rand::SeedableRng;
    let seed: [u8; 32] = r
        .u8(&format!("rng.{name}.seed"), 32)?
        .try_into()
        .expect("length checked");
    let mut rng = ChaCha8Rng::from_seed(seed);
    rng.set_stream(parse(r, &format!("rng.{name}.stream"))?);
    rng.set_word_pos(parse(r, &format!("rng.{name}.word_pos"))?);
    Ok(rng)
}

fn parse<T: std::str::FromStr>(r: &TensorReader<'_>, key: &str) -> Result<T, String> {
    let text = r.meta(key)?;
    text.parse()
        .map_err(|_| format!("metadata `{key}` = {text:?} is not a number"))
}

impl Dqn {
    /// Writes the whole agent to `path` (temporary file, then rename).
    pub fn save_checkpoint(&self, path: &Path) -> Result<(), DqnError> {
        let mut w = TensorWriter::default();
        let config = serde_json::to_string(&self.config).expect("a DqnConfig always serialises");
        w.meta("format", FORMAT)
            .meta("config", config)
            .meta("seed", self.seed.to_string());
        w.meta("env_id", self.env_id.clone());
        let c = self.counters;
        w.meta("steps", c.steps.to_string())
            .meta("updates", c.updates.to_string());
        w.meta("episodes", c.episodes.to_string())
            .meta("target_syncs", c.target_syncs.to_string());
        let MetricsSeen::Lines(lines) = self.metrics_seen else {
            unreachable!("a checkpoint is saved after the metrics file is flushed")
        };
        w.meta("metrics_lines", lines.to_string())
            .meta("kernel", Kernel::current().label());
        write_mlp(&mut w, "q_network.", &self.q_network);
        if let Some(target) = &self.target_network {
            write_mlp(&mut w, "target_network.", target);
        }
        let n = self.optimizer.v.len();
        w.f32("optimizer.m", &[self.optimizer.m.len()], &self.optimizer.m);
        w.f32("optimizer.v", &[n], &self.optimizer.v);
        w.meta("optimizer.t", self.optimizer.t.to_string());
        let r = &self.replay;
        w.meta("replay.len", r.len.to_string())
            .meta("replay.next", r.next.to_string());
        w.f32(
            "replay.observations",
            &[r.capacity, r.obs_dim],
            &r.observations,
        );
        w.f32(
            "replay.next_observations",
            &[r.capacity, r.obs_dim],
            &r.next_observations,
        );
        w.u32("replay.actions", &r.actions)
            .f32("replay.rewards", &[r.capacity], &r.rewards);
        w.u8("replay.terminated", &r.terminated)
            .u8("replay.next_masks", &r.next_masks);
        rng_meta(&mut w, "explore", &self.explore_rng);
        rng_meta(&mut w, "replay", &self.replay_rng);
        let e = &self.episode;
        w.meta("episode.started", e.started.to_string())
            .meta("episode.seed", e.seed.to_string());
        w.u32("episode.actions", &e.actions);
        w.f32(
            "episode.observation",
            &[e.observation.len()],
            &e.observation,
        );
        let names: Vec<&str> = e.terms.iter().map(|(k, _)| k.as_str()).collect();
        w.meta(
            "episode.term_names",
            serde_json::to_string(&names).expect("strings serialise"),
        );
        let mut sums = vec![e.return_, self.window.loss_sum, self.window.q_sum];
        sums.extend(e.terms.iter().map(|(_, v)| *v));
        w.f64("sums", &sums)
            .meta("window.updates", self.window.updates.to_string());
        let bytes = w.to_bytes().map_err(|what| DqnError::Checkpoint {
            file: path.into(),
            what,
        })?;
        write_atomic(path, &bytes).map_err(|source| DqnError::Io {
            file: path.into(),
            source,
        })
    }

    /// Rebuilds an agent from a checkpoint written for the same `config`,
    /// `seed` and environment; any difference or corruption is an error
    /// naming the file, and nothing is written.
    pub fn load_checkpoint<E: Env<Space = Discrete>>(
        path: &Path,
        config: DqnConfig,
        seed: u64,
        env: &E,
    ) -> Result<Self, DqnError> {
        let bytes = std::fs::read(path).map_err(|source| DqnError::Io {
            file: path.into(),
            source,
        })?;
        let refuse = |what: String| DqnError::Checkpoint {
            file: path.into(),
            what,
        };
        let mut dqn = Dqn::new(config, seed, env)?;
        let r = TensorReader::parse(&bytes).map_err(refuse)?;
        let format = r.meta("format").map_err(refuse)?;
        if format != FORMAT {
            return Err(refuse(format!("format {format:?}, expected {FORMAT:?}")));
        }
        let saved: DqnConfig = serde_json::from_str(r.meta("config").map_err(refuse)?)
            .map_err(|e| refuse(format!("unreadable config ({e})")))?;
        // The run length and the logging cadence may change (a run can be
        // extended); everything that shapes learning must match.
        let comparable = DqnConfig {
            total_steps: dqn.config.total_steps,
            checkpoint_interval: dqn.config.checkpoint_interval,
            log_interval: dqn.config.log_interval,
            ..saved
        };
        if comparable != dqn.config {
            let diff = diff_fields(&comparable, &dqn.config);
            return Err(refuse(format!(
                "written with another configuration (differs in: {diff})"
            )));
        }
        let saved_seed: u64 = parse(&r, "seed").map_err(refuse)?;
        if saved_seed != seed {
            return Err(refuse(format!(
                "written with seed {saved_seed}, this run has seed {seed}"
            )));
        }
        let env_id = r.meta("env_id").map_err(refuse)?;
        if env_id != dqn.env_id {
            return Err(refuse(format!(
                "written for environment {env_id}, this run has {}",
                dqn.env_id
            )));
        }
        // The two kernels round differently: a run continued on the other
        // one would not be the run it started as. (Checkpoints from before
        // the portable kernel have no `kernel` and were written by the fast one.)
        let saved_kernel = r.meta("kernel").unwrap_or("fast");
        let kernel = Kernel::current();
        if Kernel::mode(saved_kernel) != Kernel::mode(&kernel.label()) {
            let flag = if kernel == Kernel::Portable {
                "without"
            } else {
                "with"
            };
            return Err(refuse(format!(
                "written with the {saved_kernel} matrix kernel, this process runs the {} one: \
                 resume {flag} --deterministic",
                kernel.label()
            )));
        }
        dqn.restore(&r).map_err(refuse)?;
        // A checkpoint cannot be past the budget it was written under, nor past this
        // run's (which may be longer: a run can be extended).
        let steps = dqn.counters.steps;
        let budget = saved.total_steps.max(dqn.config.total_steps);
        if steps > budget {
            return Err(refuse(format!(
                "metadata says steps = {steps}, beyond the budget of {budget} steps it was run with"
            )));
        }
        Ok(dqn)
    }

    fn restore(&mut self, r: &TensorReader<'_>) -> Result<(), String> {
        self.counters = Counters {
            steps: parse(r, "steps")?,
            updates: parse(r, "updates")?,
            episodes: parse(r, "episodes")?,
            target_syncs: parse(r, "target_syncs")?,
        };
        self.metrics_seen = if r.meta("metrics_lines").is_ok() {
            MetricsSeen::Lines(parse(r, "metrics_lines")?)
        } else {
            MetricsSeen::Bytes(parse(r, "metrics_bytes")?)
        };
        let net = self.q_network.config().clone();
        self.q_network = read_mlp(r, "q_network.", &net)?;
        if self.target_network.is_some() {
            self.target_network = Some(read_mlp(r, "target_network.", &net)?);
        }
        let o = &mut self.optimizer;
        o.m = r.finite_f32("optimizer.m", &[o.m.len()])?;
        o.v = r.finite_f32("optimizer.v", &[o.v.len()])?;
        o.t = parse(r, "optimizer.t")?;
        let b = &mut self.replay;
        let (cap, d) = (b.capacity, b.obs_dim);
        b.len = parse(r, "replay.len")?;
        b.next = parse(r, "replay.next")?;
        if b.len > cap || b.next >= cap {
            return Err(format!(
                "replay position {}/{} outside capacity {cap}",
                b.next, b.len
            ));
        }
        b.observations = r.finite_f32("replay.observations", &[cap, d])?;
        b.next_observations = r.finite_f32("replay.next_observations", &[cap, d])?;
        b.actions = r.u32("replay.actions", cap)?;
        b.rewards = r.finite_f32("replay.rewards", &[cap])?;
        b.terminated = r.u8("replay.terminated", cap)?;
        b.next_masks = r.u8("replay.next_masks", cap * b.n_actions)?;
        self.explore_rng = read_rng(r, "explore")?;
        self.replay_rng = read_rng(r, "replay")?;
        let names: Vec<String> = serde_json::from_str(r.meta("episode.term_names")?)
            .map_err(|e| format!("metadata `episode.term_names` unreadable ({e})"))?;
        let sums = r.finite_f64("sums", 3 + names.len())?;
        let started: bool = r
            .meta("episode.started")?
            .parse()
            .map_err(|_| "bad episode.started".to_string())?;
        let seed = parse(r, "episode.seed")?;
        let actions = self.read_episode_actions(r)?;
        let observation = if started {
            r.finite_f32("episode.observation", &[d])?
        } else {
            Vec::new()
        };
        let terms = names.into_iter().zip(sums[3..].iter().copied()).collect();
        self.episode = Episode {
            started,
            seed,
            actions,
            observation,
            return_: sums[0],
            terms,
        };
        self.window = Window {
            loss_sum: sums[1],
            q_sum: sums[2],
            updates: parse(r, "window.updates")?,
            ..Window::default()
        };
        self.env_in_sync = false;
        Ok(())
    }

    fn read_episode_actions(&self, r: &TensorReader<'_>) -> Result<Vec<u32>, String> {
        // The length is not known in advance: read it from the tensor itself,
        // then check each action against the action space.
        let actions = r.u32_any("episode.actions")?;
        let n = self.replay.n_actions as u32;
        match actions.iter().find(|&&a| a >= n) {
            Some(a) => Err(format!("episode action {a} outside the {n} actions")),
            None => Ok(actions),
        }
    }
}

/// The top-level config fields that differ, for the refusal message.
fn diff_fields(a: &DqnConfig, b: &DqnConfig) -> String {
    let (a, b) = (
        serde_json::to_value(a).unwrap_or_default(),
        serde_json::to_value(b).unwrap_or_default(),
    );
    let (Some(a), Some(b)) = (a.as_object(), b.as_object()) else {
        return "?".into();
    };
    let fields: Vec<String> = a
        .iter()
        .filter(|(k, v)| b.get(*k) != Some(v))
        .map(|(k, v)| format!("`{k}` {v} vs {}", b.get(k).cloned().unwrap_or_default()))
        .collect();
    fields.join(", ")
}

#[cfg(test)]
mod tests {
    use gait_env::classic::cartpole_v1;

    use super::*;
    use crate::nn::{Network, load_mlp, save_mlp};

    #[test]
    fn a_checkpoint_whose_weights_hold_a_nan_under_a_correct_checksum_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let env = cartpole_v1();
        let config = DqnConfig {
            total_steps: 100,
            ..DqnConfig::tuned()
        };
        let mut dqn = Dqn::new(config.clone(), 7, &env).unwrap();
        dqn.q_network.params_mut()[3] = f32::NAN;
        // Written as a checkpoint is, so its checksum is right.
        let path = dir.path().join(CHECKPOINT_FILE);
        dqn.save_checkpoint(&path).unwrap();
        let Err(err) = Dqn::load_checkpoint(&path, config, 7, &env) else {
            panic!("a NaN weight is refused");
        };
        let message = err.to_string();
        assert!(
            message.contains(CHECKPOINT_FILE)
                && message.contains("`q_network.layers.0.weight` holds NaN at index 3"),
            "{message}"
        );

        // A saved network (a greedy policy, a fall module) likewise.
        let net = dir.path().join("net.safetensors");
        save_mlp(&net, &dqn.q_network).unwrap();
        let message = load_mlp(&net, None).unwrap_err().to_string();
        assert!(
            message.contains("net.safetensors") && message.contains("holds NaN at index 3"),
            "{message}"
        );
    }
}
