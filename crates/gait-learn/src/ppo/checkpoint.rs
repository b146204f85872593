//! PPO's checkpoint (`gaitlab-ppo-checkpoint-1`), written at an episode-sync
//! boundary only: actor, log-std, critic, their three Adam states, the
//! observation and reward normalisers and the episode counters, with the
//! configuration, seed, environment, iteration and step count. The
//! environments' state is not in it: the boundary's resets rebuild it.

use std::path::{Path, PathBuf};

use gait_env::{BoxSpace, Env};

use super::{Ppo, PpoConfig};
use crate::LearnError;
use crate::ObsNormalizer;
use crate::nn::io::{read_mlp, write_mlp};
use crate::nn::{Network, Optimizer};
use crate::store::{TensorReader, TensorWriter, write_atomic};

/// The checkpoint's file in a run directory.
pub const PPO_CHECKPOINT_FILE: &str = "ppo_checkpoint.safetensors";
/// The most observations a warm start's normalisers count their source's
/// statistics as (five iterations of 8 x 256 steps).
pub const WARM_START_COUNT: f64 = 10_240.0;

/// The format tag.
const FORMAT: &str = "gaitlab-ppo-checkpoint-1";

fn write_optimizer(w: &mut TensorWriter, name: &str, opt: &Optimizer) {
    w.f32(&format!("{name}.m"), &[opt.m.len()], &opt.m)
        .f32(&format!("{name}.v"), &[opt.v.len()], &opt.v)
        .meta(&format!("{name}.t"), opt.t.to_string());
}

fn write_normalizer(w: &mut TensorWriter, name: &str, norm: &ObsNormalizer) {
    w.f64(&format!("{name}.mean"), &norm.mean)
        .f64(&format!("{name}.var"), &norm.var)
        .f64(&format!("{name}.count"), &[norm.count]);
}

/// A checkpoint's configuration, refused unless it is of this format.
fn read_config(
    r: &TensorReader<'_>,
    bad: &impl Fn(String) -> LearnError,
) -> Result<PpoConfig, LearnError> {
    let meta = |key: &str| r.meta(key).map(str::to_owned).map_err(bad);
    let format = meta("format")?;
    if format != FORMAT {
        return Err(bad(format!("format {format:?} is not {FORMAT:?}")));
    }
    serde_json::from_str(&meta("config")?).map_err(|e| bad(format!("bad config: {e}")))
}

/// A normaliser of `dim` components as [`write_normalizer`] wrote it.
fn read_normalizer(
    r: &TensorReader<'_>,
    name: &str,
    dim: usize,
    bad: &impl Fn(String) -> LearnError,
) -> Result<ObsNormalizer, LearnError> {
    Ok(ObsNormalizer {
        mean: r.f64(&format!("{name}.mean"), dim).map_err(bad)?,
        var: r.f64(&format!("{name}.var"), dim).map_err(bad)?,
        count: r.f64(&format!("{name}.count"), 1).map_err(bad)?[0],
    })
}

impl Ppo {
    /// Writes the checkpoint into `run_dir` atomically; returns its path.
    pub(super) fn save_checkpoint(&self, run_dir: &Path) -> Result<PathBuf, LearnError> {
        let path = run_dir.join(PPO_CHECKPOINT_FILE);
        let bad = |what: String| LearnError::Checkpoint {
            file: path.clone(),
            what,
        };
        let mut w = TensorWriter::default();
        write_mlp(&mut w, "actor.", &self.agent.actor);
        write_mlp(&mut w, "critic.", &self.agent.critic);
        w.f32("log_std", &[self.agent.log_std.len()], &self.agent.log_std);
        write_optimizer(&mut w, "actor_opt", &self.agent.actor_opt);
        write_optimizer(&mut w, "log_std_opt", &self.agent.log_std_opt);
        write_optimizer(&mut w, "critic_opt", &self.agent.critic_opt);
        write_normalizer(&mut w, "obs_norm", &self.obs_norm);
        write_normalizer(&mut w, "return_norm", &self.reward_norm.stats);
        w.f64("env_returns", &self.reward_norm.returns)
            .meta("format", FORMAT)
            .meta(
                "episodes",
                serde_json::to_string(&self.episodes).expect("counts serialise"),
            )
            .meta("iteration", self.iteration.to_string())
            .meta("steps", self.steps.to_string())
            .meta("grad_steps", self.grad_steps.to_string())
            .meta("seed", self.seed.to_string())
            .meta("env", self.env_id.clone())
            .meta(
                "config",
                serde_json::to_string(&self.config).expect("a PpoConfig serialises"),
            );
        let bytes = w.to_bytes().map_err(bad)?;
        std::fs::create_dir_all(run_dir)
            .and_then(|()| write_atomic(&path, &bytes))
            .map_err(|e| bad(e.to_string()))?;
        Ok(path)
    }

    /// Resumes a learner from its checkpoint; refused when it was written by
    /// another format, configuration, seed or environment, or holds a
    /// non-finite value. The learner resets its environments before its
    /// first iteration (the checkpoint is at a boundary).
    pub fn load_checkpoint<E: Env<Space = BoxSpace>>(
        path: &Path,
        config: PpoConfig,
        seed: u64,
        env: &E,
    ) -> Result<Self, LearnError> {
        let mut ppo = Self::new(config, seed, env)?;
        let bad = |what: String| LearnError::Checkpoint {
            file: path.into(),
            what,
        };
        let bytes = std::fs::read(path).map_err(|e| bad(e.to_string()))?;
        let r = TensorReader::parse(&bytes).map_err(bad)?;
        let meta = |key: &str| r.meta(key).map(str::to_owned).map_err(bad);
        let saved = read_config(&r, &bad)?;
        if saved != ppo.config {
            return Err(bad(format!("written with {saved:?}, not {:?}", ppo.config)));
        }
        for (key, expected) in [("seed", seed.to_string()), ("env", ppo.env_id.clone())] {
            let found = meta(key)?;
            if found != expected {
                return Err(bad(format!("written with {key} {found}, not {expected}")));
            }
        }
        let number = |key: &str| -> Result<u64, LearnError> {
            let text = meta(key)?;
            text.parse()
                .map_err(|_| bad(format!("{key} = {text:?} is not a count")))
        };
        ppo.iteration = number("iteration")?;
        ppo.steps = number("steps")?;
        ppo.grad_steps = number("grad_steps")?;
        if !ppo
            .iteration
            .is_multiple_of(ppo.config.episode_sync_iterations)
        {
            return Err(bad(format!(
                "iteration {} is not an episode-sync boundary",
                ppo.iteration
            )));
        }
        ppo.episodes = serde_json::from_str(&meta("episodes")?)
            .map_err(|e| bad(format!("bad episodes: {e}")))?;
        if ppo.episodes.len() != ppo.config.num_envs {
            return Err(bad(format!(
                "{} episode counters for {} environments",
                ppo.episodes.len(),
                ppo.config.num_envs
            )));
        }
        let agent = &mut ppo.agent;
        agent.actor = read_mlp(&r, "actor.", agent.actor.config()).map_err(bad)?;
        agent.critic = read_mlp(&r, "critic.", agent.critic.config()).map_err(bad)?;
        agent.log_std = r.f32("log_std", &[agent.log_std.len()]).map_err(bad)?;
        for (name, opt) in [
            ("actor_opt", &mut agent.actor_opt),
            ("log_std_opt", &mut agent.log_std_opt),
            ("critic_opt", &mut agent.critic_opt),
        ] {
            opt.m = r.f32(&format!("{name}.m"), &[opt.m.len()]).map_err(bad)?;
            opt.v = r.f32(&format!("{name}.v"), &[opt.v.len()]).map_err(bad)?;
            opt.t = number(&format!("{name}.t"))?;
        }
        ppo.obs_norm = read_normalizer(&r, "obs_norm", ppo.obs_norm.mean.len(), &bad)?;
        ppo.reward_norm.stats = read_normalizer(&r, "return_norm", 1, &bad)?;
        ppo.reward_norm.returns = r.f64("env_returns", ppo.config.num_envs).map_err(bad)?;
        ppo.check_finite()
            .map_err(|what| bad(format!("holds a non-finite {what}")))?;
        Ok(ppo)
    }

    /// Takes the networks, log-std and normalisers of the run whose
    /// checkpoint `warm.checkpoint` is, its observation mapped onto this one's
    /// by `warm.inputs` (a new component gets zero weights and a normaliser of
    /// mean 0, variance 1); the optimisers, counters and schedule stay fresh.
    /// The normalisers' counts are capped at [`WARM_START_COUNT`], so that
    /// their statistics follow this run's observations within a few
    /// iterations. Refused when the source was written by another format or
    /// with other hidden widths, or does not have `warm.source_inputs`
    /// observations and this run's actions.
    pub(crate) fn warm_start(&mut self) -> Result<(), LearnError> {
        let Some(warm) = self.config.warm_start.clone() else {
            return Ok(());
        };
        let path = &warm.checkpoint;
        let bad = |what: String| LearnError::Checkpoint {
            file: path.clone(),
            what: format!("as a warm start: {what}"),
        };
        let map = warm.map();
        let beyond = warm.inputs_from.iter().find(|[to, _]| *to >= warm.inputs);
        if warm.inputs != self.obs_norm.mean.len() || beyond.is_some() {
            return Err(bad(format!(
                "maps {} observation components, this run observes {}",
                warm.inputs.max(beyond.map_or(0, |[to, _]| to + 1)),
                self.obs_norm.mean.len()
            )));
        }
        let bytes = std::fs::read(path).map_err(|e| bad(e.to_string()))?;
        let r = TensorReader::parse(&bytes).map_err(bad)?;
        let source = read_config(&r, &bad)?;
        if source.hidden != self.config.hidden {
            return Err(bad(format!(
                "its networks are {:?} wide, this run's {:?}",
                source.hidden, self.config.hidden
            )));
        }
        let n = warm.source_inputs;
        let outputs = self.agent.log_std.len();
        let actor = read_mlp(&r, "actor.", &source.network(n, outputs)).map_err(bad)?;
        let critic = read_mlp(&r, "critic.", &source.network(n, 1)).map_err(bad)?;
        let log_std = r.f32("log_std", &[outputs]).map_err(bad)?;
        let obs = read_normalizer(&r, "obs_norm", n, &bad)?;
        let returns = read_normalizer(&r, "return_norm", 1, &bad)?;
        let agent = &mut self.agent;
        agent.actor = actor.with_inputs_from(&map)?;
        agent.critic = critic.with_inputs_from(&map)?;
        agent.log_std = log_std;
        for (j, k) in map.iter().enumerate() {
            if let Some(k) = *k {
                self.obs_norm.mean[j] = obs.mean[k];
                self.obs_norm.var[j] = obs.var[k];
            }
        }
        self.obs_norm.count = obs.count.min(WARM_START_COUNT);
        self.reward_norm.stats = ObsNormalizer {
            count: returns.count.min(WARM_START_COUNT),
            ..returns
        };
        self.check_finite()
            .map_err(|what| bad(format!("holds a non-finite {what}")))
    }

    /// The first state component that is not finite, by name.
    fn check_finite(&self) -> Result<(), &'static str> {
        let a = &self.agent;
        let f32s: [(&str, &[f32]); 9] = [
            ("actor weight", a.actor.params()),
            ("critic weight", a.critic.params()),
            ("log_std", &a.log_std),
            ("actor Adam moment", &a.actor_opt.m),
            ("actor Adam moment", &a.actor_opt.v),
            ("log_std Adam moment", &a.log_std_opt.m),
            ("log_std Adam moment", &a.log_std_opt.v),
            ("critic Adam moment", &a.critic_opt.m),
            ("critic Adam moment", &a.critic_opt.v),
        ];
        if let Some((what, _)) = f32s.iter().find(|(_, v)| v.iter().any(|x| !x.is_finite())) {
            return Err(what);
        }
        let (o, s) = (&self.obs_norm, &self.reward_norm.stats);
        let f64s: [(&'static str, &[f64]); 5] = [
            ("observation mean", &o.mean),
            ("observation variance", &o.var),
            ("return variance", &s.var),
            ("return mean", &s.mean),
            ("environment return", &self.reward_norm.returns),
        ];
        match f64s.iter().find(|(_, v)| v.iter().any(|x| !x.is_finite())) {
            Some((what, _)) => Err(what),
            None if !(o.count.is_finite() && s.count.is_finite()) => Err("normaliser count"),
            None => Ok(()),
        }
    }
}
