//! The rollout: sample actions for every environment from one batched
//! forward pass, step the environments, and store what the update needs.

use gait_env::{BoxSpace, Env, EnvError, derive_rng, derive_seed_indexed};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::Ppo;
use super::agent::standard_normal;
use super::rollout::Rollout;
use crate::LearnError;
use crate::nn::{Network, Tape};

/// What one environment's step left: the step's observation, reward and
/// ends, and the first observation of the next episode if it ended.
pub(super) struct EnvOutcome {
    observation: Vec<f32>,
    reward: f32,
    terminated: bool,
    truncated: bool,
    reset: Option<Vec<f32>>,
}

/// Steps every environment with its action (resetting the ones whose episode
/// ends), given the per-environment episode counters and the run's seed.
pub(super) type StepAll<E> =
    fn(&mut [E], Vec<Vec<f32>>, &mut [u64], u64) -> Vec<Result<EnvOutcome, EnvError>>;

/// The reset seed of environment `env`'s episode number `episode`.
fn episode_seed(seed: u64, env: usize, episode: u64) -> u64 {
    derive_seed_indexed(
        derive_seed_indexed(seed, "ppo-env", env as u64),
        "episode",
        episode,
    )
}

fn step_one<E: Env<Space = BoxSpace>>(
    env: &mut E,
    action: Vec<f32>,
    index: usize,
    episodes: &mut u64,
    seed: u64,
) -> Result<EnvOutcome, EnvError> {
    let step = env.step(action)?;
    let reset = if step.done() {
        *episodes += 1;
        Some(env.reset(Some(episode_seed(seed, index, *episodes)))?)
    } else {
        None
    };
    Ok(EnvOutcome {
        reward: step.reward.total(),
        terminated: step.terminated,
        truncated: step.truncated,
        observation: step.observation,
        reset,
    })
}

/// [`StepAll`] on rayon's threads, one task per environment.
pub(super) fn step_in_parallel<E: Env<Space = BoxSpace> + Send>(
    envs: &mut [E],
    actions: Vec<Vec<f32>>,
    episodes: &mut [u64],
    seed: u64,
) -> Vec<Result<EnvOutcome, EnvError>> {
    envs.par_iter_mut()
        .zip(actions)
        .zip(episodes.par_iter_mut())
        .enumerate()
        .map(|(i, ((env, action), episodes))| step_one(env, action, i, episodes, seed))
        .collect()
}

impl Ppo {
    /// One iteration's rollout, with its advantages; and the (return,
    /// length) of every episode that ended in it.
    pub(super) fn collect<E: Env<Space = BoxSpace>>(
        &mut self,
        envs: &mut [E],
        step_all: StepAll<E>,
    ) -> Result<(Rollout, Vec<(f64, u64)>), LearnError> {
        let (n, act_dim) = (self.config.num_envs, self.actions.dim());
        let round = derive_seed_indexed(self.seed, "ppo-actions", self.iteration);
        let mut rngs: Vec<ChaCha8Rng> = (0..n)
            .map(|i| derive_rng(round, &format!("env-{i}")))
            .collect();
        let mut rollout = Rollout::new(n);
        let mut finished = Vec::new();
        let (mut actor_tape, mut critic_tape) = (Tape::new(), Tape::new());
        for _ in 0..self.config.rollout_steps {
            rollout.observations.extend_from_slice(&self.next_obs);
            rollout.mirrored.extend_from_slice(&self.next_mirrored);
            let means = self
                .agent
                .actor
                .forward(&self.next_obs, n, &mut actor_tape)
                .to_vec();
            let values = self
                .agent
                .critic
                .forward(&self.next_obs, n, &mut critic_tape);
            rollout.values.extend_from_slice(values);
            let mut to_envs = Vec::with_capacity(n);
            for (mean, rng) in means.chunks_exact(act_dim).zip(&mut rngs) {
                let draw: Vec<f32> = mean
                    .iter()
                    .zip(&self.agent.log_std)
                    .map(|(&mu, &log_std)| mu + log_std.exp() * standard_normal(rng))
                    .collect();
                rollout.log_probs.push(self.agent.log_prob(mean, &draw));
                to_envs.push(self.actions.clip(&draw));
                rollout.actions.extend(draw);
            }
            let outcomes: Vec<EnvOutcome> = step_all(envs, to_envs, &mut self.episodes, self.seed)
                .into_iter()
                .collect::<Result<_, _>>()
                .map_err(|source| LearnError::Env {
                    step: self.steps,
                    source,
                })?;
            self.steps += n as u64;
            finished.extend(self.count_episodes(&outcomes));
            let rewards = self.learning_rewards(&outcomes, &mut critic_tape);
            rollout.rewards.extend(rewards);
            rollout
                .dones
                .extend(outcomes.iter().map(|o| o.terminated || o.truncated));
        }
        let next_values = self
            .agent
            .critic
            .forward(&self.next_obs, n, &mut critic_tape)
            .to_vec();
        rollout.compute_gae(&next_values, self.config.gamma, self.config.gae_lambda);
        Ok((rollout, finished))
    }

    /// Adds each step to its episode's return and length; the episodes that ended.
    fn count_episodes(&mut self, outcomes: &[EnvOutcome]) -> Vec<(f64, u64)> {
        let mut ended = Vec::new();
        for (running, o) in self.episode_return.iter_mut().zip(outcomes) {
            running.0 += f64::from(o.reward);
            running.1 += 1;
            if o.terminated || o.truncated {
                ended.push(std::mem::take(running));
            }
        }
        ended
    }

    /// The rewards PPO learns from: normalised and clipped, plus the
    /// bootstrap `γ V(final observation)` of a truncated (not terminated)
    /// step. Moves `next_obs` on to the observations after the step.
    fn learning_rewards(&mut self, outcomes: &[EnvOutcome], tape: &mut Tape) -> Vec<f32> {
        let next_raw: Vec<f32> = outcomes
            .iter()
            .flat_map(|o| o.reset.as_deref().unwrap_or(&o.observation).iter().copied())
            .collect();
        if self.config.normalize_observations {
            self.obs_norm.update(&next_raw);
        }
        self.set_next_observations(&next_raw);
        let raw: Vec<f32> = outcomes.iter().map(|o| o.reward).collect();
        let dones: Vec<bool> = outcomes
            .iter()
            .map(|o| o.terminated || o.truncated)
            .collect();
        let (gamma, clip) = (self.config.gamma, self.config.reward_clip);
        let mut rewards = if self.config.normalize_rewards {
            self.reward_norm.normalize(&raw, &dones, gamma, clip)
        } else {
            raw
        };
        let truncated: Vec<usize> = (0..outcomes.len())
            .filter(|&i| outcomes[i].truncated && !outcomes[i].terminated)
            .collect();
        if !truncated.is_empty() {
            let finals: Vec<f32> = truncated
                .iter()
                .flat_map(|&i| outcomes[i].observation.iter().copied())
                .collect();
            let finals = self.normalise(&finals);
            let values = self.agent.critic.forward(&finals, truncated.len(), tape);
            for (&i, v) in truncated.iter().zip(values) {
                rewards[i] += gamma * v;
            }
        }
        rewards
    }
}
