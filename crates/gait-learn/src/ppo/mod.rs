//! Proximal policy optimisation (Schulman et al. 2017) for box action
//! spaces, after CleanRL's `ppo_continuous_action.py` (Huang et al. 2022).
//!
//! Each iteration collects `rollout_steps` steps from each of `num_envs`
//! environments, stepped side by side on rayon's threads, with a Gaussian
//! policy (a network's mean, a learned state-independent log-std); computes
//! GAE(γ, λ) advantages; and runs `update_epochs` passes of shuffled
//! minibatches over the clipped surrogate, the clipped value loss and the
//! entropy bonus, under one global gradient-norm clip. Observations are
//! normalised by their running statistics, rewards by the running spread of
//! the discounted return (Gymnasium's `NormalizeObservation` and
//! `NormalizeReward`, as CleanRL wraps its environments).
//!
//! Implementation details, and where they differ from CleanRL:
//! * A Gaussian draw is clipped into the box before the environment sees it
//!   (the contract refuses actions outside it); its log-probability is of the
//!   unclipped draw, as CleanRL's `ClipAction` wrapper leaves it.
//! * **Deviation:** a truncated step (time limit) bootstraps: its reward gets
//!   `γ V(final observation)`, so the time limit is not a fall. CleanRL treats
//!   truncation as termination.
//! * Every random stream is derived from the seed: the draws of environment
//!   `i` in iteration `k` from `(seed, k, i)`, the minibatch order from
//!   `(seed, k)`, an episode's reset from `(seed, i, episode)`. Results do not
//!   depend on thread scheduling.
//! * Environments cannot be checkpointed, so every `episode_sync_iterations`
//!   iterations all of them are reset from derived seeds and a checkpoint is
//!   written there; a stop is honoured only at such a boundary, and a
//!   resumed run continues bit for bit (`tests/ppo.rs`).
//! * Three Adam states (actor, log-std, critic) with CleanRL's ε = 1e-5: the
//!   same arithmetic as its one Adam over the agent's parameters.
//!
//! Limitations: a state-independent standard deviation (no SDE); the
//! reward normaliser is shared by all environments, as Gymnasium's vector
//! wrapper.

mod agent;
mod checkpoint;
mod collect;
mod config;
mod learner;
mod metrics;
mod rollout;
mod update;

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use gait_env::{BoxSpace, Env, derive_rng, derive_seed_indexed};

pub use checkpoint::PPO_CHECKPOINT_FILE;
use collect::StepAll;
pub use config::{MirrorMaps, PpoConfig, WarmStart};
pub use metrics::{IterationMetrics, PPO_METRICS_FILE};

use self::agent::Agent;
use self::rollout::RewardNormalizer;
use crate::learner::Trained;
use crate::nn::{Mlp, Network};
use crate::{BoxPolicy, LearnError, ObsNormalizer};

/// A PPO learner of a box action space.
#[derive(Debug, Clone)]
pub struct Ppo {
    config: PpoConfig,
    seed: u64,
    env_id: String,
    actions: BoxSpace,
    agent: Agent,
    obs_norm: ObsNormalizer,
    reward_norm: RewardNormalizer,
    /// Episodes each environment has ended (their reset seeds' index).
    episodes: Vec<u64>,
    iteration: u64,
    steps: u64,
    grad_steps: u64,
    // Not checkpointed: the next boundary's reset rebuilds them.
    /// The observations the next actions are chosen on, normalised.
    next_obs: Vec<f32>,
    /// Their mirror images, normalised as they are (with a mirror loss only).
    next_mirrored: Vec<f32>,
    /// Each environment's running episode return and length.
    episode_return: Vec<(f64, u64)>,
    envs_synced: bool,
    started: Instant,
}

impl Ppo {
    /// A fresh learner for environments like `env`, its networks drawn from the seed.
    pub fn new<E: Env<Space = BoxSpace>>(
        config: PpoConfig,
        seed: u64,
        env: &E,
    ) -> Result<Self, LearnError> {
        config.validate()?;
        let actions = env.action_space().clone();
        let obs_dim = env.observation_space().dim();
        match &config.mirror {
            Some(mirror) => mirror.validate(obs_dim, actions.dim())?,
            None if config.mirror_coef > 0.0 => {
                return Err(LearnError::BadConfig {
                    learner: "ppo",
                    field: "mirror_coef",
                    value: config.mirror_coef.to_string(),
                    expected: "a mirror image of the observations and actions (a robot with a [mirror])",
                });
            }
            None => {}
        }
        let agent = Agent::new(
            &config,
            obs_dim,
            actions.dim(),
            &mut derive_rng(seed, "ppo-init"),
        )?;
        let n = config.num_envs;
        Ok(Self {
            env_id: env.id().to_string(),
            actions,
            agent,
            obs_norm: ObsNormalizer::new(obs_dim),
            reward_norm: RewardNormalizer::new(n),
            episodes: vec![0; n],
            iteration: 0,
            steps: 0,
            grad_steps: 0,
            next_obs: Vec::new(),
            next_mirrored: Vec::new(),
            episode_return: vec![(0.0, 0); n],
            envs_synced: false,
            started: Instant::now(),
            config,
            seed,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &PpoConfig {
        &self.config
    }

    /// Environment steps taken (all environments together).
    pub fn steps_taken(&self) -> u64 {
        self.steps
    }

    /// Iterations finished.
    pub fn iteration(&self) -> u64 {
        self.iteration
    }

    /// Gradient steps taken (minibatches), for smoke tests.
    pub fn grad_steps(&self) -> u64 {
        self.grad_steps
    }

    /// The actor's mean network, the log-std and the critic.
    pub fn networks(&self) -> (&Mlp, &[f32], &Mlp) {
        (&self.agent.actor, &self.agent.log_std, &self.agent.critic)
    }

    /// The deterministic policy: the actor's mean under the current
    /// observation normaliser, clipped into the box.
    pub fn policy(&self) -> BoxPolicy {
        let (mean, std) = self.obs_stats();
        let box_ = (self.actions.low.clone(), self.actions.high.clone());
        BoxPolicy::new(self.agent.actor.clone(), (mean, std), box_)
    }

    /// The normaliser's mean and std as the networks see them (0 and 1
    /// when observations are not normalised).
    fn obs_stats(&self) -> (Vec<f32>, Vec<f32>) {
        let n = self.obs_norm.mean.len();
        if self.config.normalize_observations {
            (
                self.obs_norm.mean.iter().map(|&m| m as f32).collect(),
                self.obs_norm.std(),
            )
        } else {
            (vec![0.0; n], vec![1.0; n])
        }
    }

    /// This iteration's learning rate: annealed linearly from
    /// `learning_rate` to 0 over the budget's iterations, as CleanRL's.
    fn learning_rate_now(&self) -> f32 {
        if !self.config.anneal_lr {
            return self.config.learning_rate;
        }
        let frac = 1.0 - self.iteration as f64 / self.config.iterations() as f64;
        (frac.max(0.0) * f64::from(self.config.learning_rate)) as f32
    }

    /// Trains whole iterations until `until_step`, stepping the environments
    /// with `step_all`. The loop of the algorithm, top to bottom.
    fn train<E: Env<Space = BoxSpace>>(
        &mut self,
        envs: &mut [E],
        until_step: u64,
        run_dir: &Path,
        stop: Option<&AtomicBool>,
        step_all: StepAll<E>,
    ) -> Result<Trained, LearnError> {
        if envs.len() != self.config.num_envs {
            let value = envs.len().to_string();
            let expected = "the number of environments passed to train_until";
            return Err(LearnError::BadConfig {
                learner: "ppo",
                field: "num_envs",
                value,
                expected,
            });
        }
        while self.steps < until_step {
            if self
                .iteration
                .is_multiple_of(self.config.episode_sync_iterations)
            {
                // A boundary: the state here, with the resets below derived
                // from the iteration, is all a resumed run needs.
                let checkpoint = self.save_checkpoint(run_dir)?;
                if stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
                    return Ok(Trained::Stopped {
                        checkpoint: Some(checkpoint),
                    });
                }
                self.sync_envs(envs)?;
            } else if !self.envs_synced {
                // Only a learner restored off a boundary gets here (none is
                // written so); it trains on, but no longer bit for bit.
                self.sync_envs(envs)?;
            }
            self.iterate(envs, run_dir, step_all)?;
        }
        Ok(Trained::Reached)
    }

    /// Resets every environment from seeds derived from the iteration and
    /// restarts the episode bookkeeping.
    fn sync_envs<E: Env<Space = BoxSpace>>(&mut self, envs: &mut [E]) -> Result<(), LearnError> {
        let round = derive_seed_indexed(self.seed, "ppo-sync", self.iteration);
        let mut raw = Vec::new();
        for (i, env) in envs.iter_mut().enumerate() {
            let obs = env.reset(Some(derive_seed_indexed(round, "env", i as u64)));
            raw.extend(obs.map_err(|source| LearnError::Env {
                step: self.steps,
                source,
            })?);
        }
        if self.config.normalize_observations {
            self.obs_norm.update(&raw);
        }
        self.set_next_observations(&raw);
        self.reward_norm.returns.fill(0.0);
        self.episode_return.fill((0.0, 0));
        self.envs_synced = true;
        Ok(())
    }

    /// Moves the next observations on to `raw`'s rows, normalised, and their
    /// mirror images with them when the mirror loss is on.
    fn set_next_observations(&mut self, raw: &[f32]) {
        self.next_obs = self.normalise(raw);
        if let Some(mirror) = self.config.active_mirror() {
            let mut image = Vec::with_capacity(raw.len());
            MirrorMaps::apply(&mirror.observation, raw, &mut image);
            self.next_mirrored = self.normalise(&image);
        }
    }

    /// Rows of raw observations as the networks see them.
    fn normalise(&self, raw: &[f32]) -> Vec<f32> {
        let (mean, std) = self.obs_stats();
        let mut out = Vec::with_capacity(raw.len());
        let mut row = Vec::with_capacity(mean.len());
        for obs in raw.chunks_exact(mean.len()) {
            BoxPolicy::normalise_into(&mean, &std, obs, &mut row);
            out.extend_from_slice(&row);
        }
        out
    }

    /// One iteration: collect, estimate advantages, update, log.
    fn iterate<E: Env<Space = BoxSpace>>(
        &mut self,
        envs: &mut [E],
        run_dir: &Path,
        step_all: StepAll<E>,
    ) -> Result<(), LearnError> {
        let started = Instant::now();
        let learning_rate = self.learning_rate_now();
        self.agent.set_learning_rate(&self.config, learning_rate);
        let (rollout, finished) = self.collect(envs, step_all)?;
        let mut rng = derive_rng(
            derive_seed_indexed(self.seed, "ppo-minibatches", self.iteration),
            "shuffle",
        );
        let stats = update::update(
            &mut self.agent,
            &self.config,
            &rollout,
            &mut rng,
            self.steps,
        )?;
        let params = [
            self.agent.actor.params(),
            &self.agent.log_std,
            self.agent.critic.params(),
        ];
        if params.iter().any(|p| p.iter().any(|x| !x.is_finite())) {
            let what = "a network parameter".into();
            return Err(LearnError::Diverged {
                learner: "ppo",
                step: self.steps,
                what,
            });
        }
        self.grad_steps += stats.grad_steps;
        let n = finished.len() as f64;
        let mean =
            |f: fn(&(f64, u64)) -> f64| (n > 0.0).then(|| finished.iter().map(f).sum::<f64>() / n);
        let seconds = started.elapsed().as_secs_f64();
        let metrics = IterationMetrics {
            iteration: self.iteration,
            steps: self.steps,
            wall_s: self.started.elapsed().as_secs_f64(),
            episodes: finished.len(),
            mean_return: mean(|e| e.0),
            mean_length: mean(|e| e.1 as f64),
            policy_loss: stats.policy_loss,
            value_loss: stats.value_loss,
            entropy: stats.entropy,
            approx_kl: stats.approx_kl,
            clipfrac: stats.clipfrac,
            explained_variance: Some(rollout.explained_variance()).filter(|v| v.is_finite()),
            mean_std: self
                .agent
                .log_std
                .iter()
                .map(|s| f64::from(s.exp()))
                .sum::<f64>()
                / self.agent.log_std.len() as f64,
            learning_rate,
            steps_per_s: rollout.len() as f64 / seconds.max(1e-9),
            mirror_loss: self.config.active_mirror().map(|_| stats.mirror_loss),
        };
        metrics::append(run_dir, &metrics)?;
        self.iteration += 1;
        Ok(())
    }

    fn config_table(&self) -> String {
        let table = toml::to_string(&self.config).expect("a PpoConfig serialises");
        format!("learner = \"ppo\"\n\n[ppo]\n{table}")
    }
}
