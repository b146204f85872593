//! The cross-entropy method (Rubinstein 1999; Szita and Lőrincz 2006 for
//! policies) over a small deterministic network: the reference learner of
//! box action spaces, simple enough that a test of the continuous contract
//! does not also test a gradient method.
//!
//! Each generation draws `population` parameter vectors from a diagonal
//! Gaussian, runs each for `episodes_per_candidate` episodes, and moves the
//! Gaussian to the mean and spread of the best `elite_fraction` of them (the
//! spread floored at `min_std`). A generation's draws and episode seeds are
//! derived from the run's seed and the generation's index, so the state to
//! resume is the Gaussian, the generation and the step count: a checkpoint
//! written between generations resumes bit for bit.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use gait_env::{BoxSpace, Env, derive_rng, derive_seed_indexed};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::learner::{Learner, Policy, Trained};
use crate::nn::{Activation, Init, Mlp, MlpConfig, Network};
use crate::store::{TensorReader, TensorWriter, write_atomic};
use crate::{BoxPolicy, LearnError};

/// The checkpoint's file in a run directory.
pub const CEM_CHECKPOINT_FILE: &str = "cem_checkpoint.safetensors";

/// The cross-entropy method's settings (a preset's `learner = "cem"` table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CemConfig {
    /// The budget (environment steps).
    pub total_steps: u64,
    /// Hidden layers' widths (tanh); the output layer is linear.
    pub hidden: Vec<usize>,
    /// Candidates a generation.
    pub population: usize,
    /// The share of the population that moves the Gaussian, in (0, 1].
    pub elite_fraction: f64,
    /// Each parameter's first spread.
    pub initial_std: f32,
    /// The spread never falls below this (keeps exploring).
    pub min_std: f32,
    /// Episodes a candidate is scored over (the mean return).
    pub episodes_per_candidate: usize,
}

impl Default for CemConfig {
    fn default() -> Self {
        Self {
            total_steps: 100_000,
            hidden: vec![16],
            population: 32,
            elite_fraction: 0.2,
            initial_std: 0.5,
            min_std: 0.02,
            episodes_per_candidate: 1,
        }
    }
}

impl CemConfig {
    /// Checks every field's range, naming the first out of it.
    pub fn validate(&self) -> Result<(), LearnError> {
        let bad = |field, value: String, expected| LearnError::BadConfig {
            learner: "cem",
            field,
            value,
            expected,
        };
        if self.population < 2 {
            return Err(bad("population", self.population.to_string(), "at least 2"));
        }
        if !(self.elite_fraction > 0.0 && self.elite_fraction <= 1.0) {
            let value = self.elite_fraction.to_string();
            return Err(bad("elite_fraction", value, "in (0, 1]"));
        }
        if !(self.initial_std > 0.0 && self.initial_std.is_finite()) {
            return Err(bad("initial_std", self.initial_std.to_string(), "positive"));
        }
        if !(self.min_std >= 0.0 && self.min_std <= self.initial_std) {
            return Err(bad(
                "min_std",
                self.min_std.to_string(),
                "in [0, initial_std]",
            ));
        }
        if self.episodes_per_candidate == 0 {
            return Err(bad("episodes_per_candidate", "0".into(), "at least 1"));
        }
        if self.hidden.contains(&0) {
            return Err(bad(
                "hidden",
                format!("{:?}", self.hidden),
                "widths above 0",
            ));
        }
        Ok(())
    }

    fn network(&self, inputs: usize, outputs: usize) -> MlpConfig {
        let mut layers: Vec<(usize, Activation)> =
            self.hidden.iter().map(|&w| (w, Activation::Tanh)).collect();
        layers.push((outputs, Activation::Linear));
        MlpConfig::new(inputs, &layers, Init::TorchDefault)
    }
}

/// A cross-entropy-method learner of a box action space.
#[derive(Debug, Clone)]
pub struct Cem {
    config: CemConfig,
    seed: u64,
    network: MlpConfig,
    actions: BoxSpace,
    mean: Vec<f32>,
    std: Vec<f32>,
    generation: u64,
    steps: u64,
}

impl Cem {
    /// A fresh learner for `env`, its Gaussian centred on a network drawn from
    /// the seed.
    pub fn new<E: Env<Space = BoxSpace>>(
        config: CemConfig,
        seed: u64,
        env: &E,
    ) -> Result<Self, LearnError> {
        config.validate()?;
        let actions = env.action_space().clone();
        let network = config.network(env.observation_space().dim(), actions.dim());
        let mut rng = derive_rng(seed, "cem-init");
        let mean = Mlp::new(network.clone(), &mut rng)?.params().to_vec();
        let std = vec![config.initial_std; mean.len()];
        Ok(Self {
            config,
            seed,
            network,
            actions,
            mean,
            std,
            generation: 0,
            steps: 0,
        })
    }

    /// Generations finished.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    fn policy_of(&self, params: Vec<f32>) -> Result<BoxPolicy, LearnError> {
        let mlp = Mlp::from_params(self.network.clone(), params)?;
        let n = self.network.inputs;
        Ok(BoxPolicy::new(
            mlp,
            (vec![0.0; n], vec![1.0; n]),
            (self.actions.low.clone(), self.actions.high.clone()),
        ))
    }

    /// One generation: draw, score, refit the Gaussian.
    fn generation_step<E: Env<Space = BoxSpace>>(&mut self, env: &mut E) -> Result<(), LearnError> {
        let mut rng = derive_rng(
            derive_seed_indexed(self.seed, "cem-generation", self.generation),
            "draws",
        );
        let mut scored: Vec<(f64, Vec<f32>)> = Vec::with_capacity(self.config.population);
        for candidate in 0..self.config.population {
            let params: Vec<f32> = self
                .mean
                .iter()
                .zip(&self.std)
                .map(|(&m, &s)| m + s * standard_normal(&mut rng))
                .collect();
            let mut policy = self.policy_of(params.clone())?;
            let mut total = 0.0;
            for e in 0..self.config.episodes_per_candidate {
                let index = (self.generation * self.config.population as u64 + candidate as u64)
                    * self.config.episodes_per_candidate as u64
                    + e as u64;
                let episode_seed = derive_seed_indexed(self.seed, "cem-episode", index);
                total += self.episode(env, &mut policy, episode_seed)?;
            }
            scored.push((total / self.config.episodes_per_candidate as f64, params));
        }
        // Best first; ties keep the draw order, so the refit is deterministic.
        scored.sort_by(|a, b| b.0.total_cmp(&a.0));
        let elite =
            ((self.config.population as f64 * self.config.elite_fraction).ceil() as usize).max(1);
        let n = elite as f32;
        for (j, (mean, std)) in self.mean.iter_mut().zip(&mut self.std).enumerate() {
            let m = scored[..elite].iter().map(|(_, p)| p[j]).sum::<f32>() / n;
            let v = scored[..elite]
                .iter()
                .map(|(_, p)| (p[j] - m).powi(2))
                .sum::<f32>()
                / n;
            *mean = m;
            *std = v.sqrt().max(self.config.min_std);
        }
        if self.mean.iter().any(|m| !m.is_finite()) {
            return Err(LearnError::Diverged {
                learner: "cem",
                step: self.steps,
                what: "the Gaussian's mean".into(),
            });
        }
        self.generation += 1;
        Ok(())
    }

    fn episode<E: Env<Space = BoxSpace>>(
        &mut self,
        env: &mut E,
        policy: &mut BoxPolicy,
        seed: u64,
    ) -> Result<f64, LearnError> {
        let env_err = |step, source| LearnError::Env { step, source };
        let mut observation = env.reset(Some(seed)).map_err(|e| env_err(self.steps, e))?;
        let mut total = 0.0;
        loop {
            let step = env
                .step(policy.act(&observation))
                .map_err(|e| env_err(self.steps, e))?;
            self.steps += 1;
            total += f64::from(step.reward.total());
            if step.done() {
                return Ok(total);
            }
            observation = step.observation;
        }
    }

    /// Writes the checkpoint into `run_dir` atomically.
    fn save_checkpoint(&self, run_dir: &Path) -> Result<std::path::PathBuf, LearnError> {
        let path = run_dir.join(CEM_CHECKPOINT_FILE);
        let mut w = TensorWriter::default();
        let n = self.mean.len();
        w.f32("mean", &[n], &self.mean)
            .f32("std", &[n], &self.std)
            .meta("format", "gaitlab-cem-checkpoint-1")
            .meta("generation", self.generation.to_string())
            .meta("steps", self.steps.to_string())
            .meta("seed", self.seed.to_string())
            .meta(
                "config",
                serde_json::to_string(&self.config).expect("a CemConfig serialises"),
            );
        let bytes = w.to_bytes().map_err(|what| LearnError::Checkpoint {
            file: path.clone(),
            what,
        })?;
        std::fs::create_dir_all(run_dir)
            .and_then(|()| write_atomic(&path, &bytes))
            .map_err(|e| LearnError::Checkpoint {
                file: path.clone(),
                what: e.to_string(),
            })?;
        Ok(path)
    }

    /// Resumes a learner from its checkpoint; refused when the checkpoint was
    /// written by another seed, configuration or environment.
    pub fn load_checkpoint<E: Env<Space = BoxSpace>>(
        path: &Path,
        config: CemConfig,
        seed: u64,
        env: &E,
    ) -> Result<Self, LearnError> {
        let mut cem = Self::new(config, seed, env)?;
        let bad = |what: String| LearnError::Checkpoint {
            file: path.into(),
            what,
        };
        let bytes = std::fs::read(path).map_err(|e| bad(e.to_string()))?;
        let r = TensorReader::parse(&bytes).map_err(bad)?;
        let saved: CemConfig = serde_json::from_str(r.meta("config").map_err(bad)?)
            .map_err(|e| bad(format!("bad config: {e}")))?;
        if saved != cem.config {
            return Err(bad(format!("written with {saved:?}, not {:?}", cem.config)));
        }
        if r.meta("seed").map_err(bad)? != seed.to_string() {
            return Err(bad(format!(
                "written with seed {}, not {seed}",
                r.meta("seed").map_err(bad)?
            )));
        }
        let number = |key: &str| -> Result<u64, LearnError> {
            let text = r.meta(key).map_err(bad)?;
            text.parse()
                .map_err(|_| bad(format!("{key} = {text:?} is not a count")))
        };
        cem.generation = number("generation")?;
        cem.steps = number("steps")?;
        let n = cem.mean.len();
        cem.mean = r.f32("mean", &[n]).map_err(bad)?;
        cem.std = r.f32("std", &[n]).map_err(bad)?;
        if cem.mean.iter().chain(&cem.std).any(|x| !x.is_finite()) {
            return Err(bad("holds a non-finite mean or spread".into()));
        }
        Ok(cem)
    }
}

/// One standard normal draw (Box-Muller).
fn standard_normal(rng: &mut impl Rng) -> f32 {
    let u1: f32 = rng.random::<f32>().max(f32::MIN_POSITIVE);
    let u2: f32 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
}

impl<E: Env<Space = BoxSpace>> Learner<E> for Cem {
    fn steps(&self) -> u64 {
        self.steps
    }

    fn train_until(
        &mut self,
        envs: &mut [E],
        until_step: u64,
        run_dir: &Path,
        stop: Option<&AtomicBool>,
    ) -> Result<Trained, LearnError> {
        while self.steps < until_step {
            if stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
                let checkpoint = self.save_checkpoint(run_dir)?;
                return Ok(Trained::Stopped {
                    checkpoint: Some(checkpoint),
                });
            }
            self.generation_step(&mut envs[0])?;
        }
        self.save_checkpoint(run_dir)?;
        Ok(Trained::Reached)
    }

    fn greedy_policy(&self) -> Box<dyn Policy<BoxSpace>> {
        Box::new(
            self.policy_of(self.mean.clone())
                .expect("the mean fits the network"),
        )
    }

    fn config_toml(&self) -> String {
        let table = toml::to_string(&self.config).expect("a CemConfig serialises");
        format!("learner = \"cem\"\n\n[cem]\n{table}")
    }
}
