//! PPO's update: epochs of shuffled minibatches, each one step of Adam on
//! `L = L_clip - ent_coef · H + vf_coef · L_value` (Schulman et al. 2017,
//! CleanRL's `ppo_continuous_action.py`), gradients written out by hand.
//!
//! For the Gaussian `π(a|s) = N(μ(s), σ²)`, `σ = exp(log_std)`:
//! `∂ log π / ∂μ = (a - μ) / σ²`, `∂ log π / ∂ log_std = (a - μ)² / σ² - 1`,
//! and the entropy `Σ (½ + ½ ln 2π + log_std)` has gradient 1 per log_std.
//!
//! With a mirror loss (`mirror_coef` > 0), `mirror_coef · mean_j (μ(s) - M_a
//! μ(M_s s))_j²` is added: the actor runs once on the minibatch and its mirror
//! images together, and the gradient reaches the mean through both.

use rand::Rng;
use rand::seq::SliceRandom;

use super::PpoConfig;
use super::agent::Agent;
use super::rollout::Rollout;
use crate::LearnError;
use crate::nn::{Network, Tape, clip_grad_norm};

/// What an update measured, averaged over its minibatches (approx_kl: the
/// last minibatch's, as CleanRL logs it and checks `target_kl`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct UpdateStats {
    /// The clipped surrogate loss.
    pub policy_loss: f64,
    /// The (clipped) value loss, before `vf_coef`.
    pub value_loss: f64,
    /// The Gaussian's entropy (nats).
    pub entropy: f64,
    /// `mean((r - 1) - ln r)` (Schulman's estimator k3) of the last minibatch.
    pub approx_kl: f64,
    /// The share of samples whose ratio left `1 ± clip_coef`.
    pub clipfrac: f64,
    /// Gradient steps taken.
    pub grad_steps: u64,
    /// The mirror loss before its coefficient (0 without one).
    pub mirror_loss: f64,
}

/// Scratch buffers of one minibatch, reused across minibatches.
#[derive(Default)]
struct Minibatch {
    observations: Vec<f32>,
    /// The observations and their mirror images, the actor's input under a
    /// mirror loss.
    actor_input: Vec<f32>,
    actor_tape: Tape,
    critic_tape: Tape,
    d_mean: Vec<f32>,
    d_value: Vec<f32>,
    grads: Vec<f32>,
}

/// Runs the update epochs over `rollout`; `step` is the learner's step count
/// (for a divergence error).
pub(super) fn update(
    agent: &mut Agent,
    config: &PpoConfig,
    rollout: &Rollout,
    rng: &mut impl Rng,
    step: u64,
) -> Result<UpdateStats, LearnError> {
    let mut order: Vec<usize> = (0..rollout.len()).collect();
    let mut scratch = Minibatch::default();
    let (mut total, mut count) = (UpdateStats::default(), 0.0);
    for _ in 0..config.update_epochs {
        order.shuffle(rng);
        for rows in order.chunks(config.minibatch_size()) {
            let stats = minibatch_step(agent, config, rollout, rows, &mut scratch, step)?;
            total.policy_loss += stats.policy_loss;
            total.value_loss += stats.value_loss;
            total.clipfrac += stats.clipfrac;
            total.mirror_loss += stats.mirror_loss;
            total.approx_kl = stats.approx_kl;
            total.grad_steps += 1;
            count += 1.0;
        }
        // CleanRL's early stop looks at the epoch's last minibatch.
        if config
            .target_kl
            .is_some_and(|kl| total.approx_kl > f64::from(kl))
        {
            break;
        }
    }
    total.policy_loss /= count;
    total.value_loss /= count;
    total.clipfrac /= count;
    total.mirror_loss /= count;
    total.entropy = f64::from(agent.entropy());
    Ok(total)
}

/// One gradient step on the minibatch `rows`.
fn minibatch_step(
    agent: &mut Agent,
    config: &PpoConfig,
    rollout: &Rollout,
    rows: &[usize],
    mb: &mut Minibatch,
    step: u64,
) -> Result<UpdateStats, LearnError> {
    let (m, obs_dim, act_dim) = (rows.len(), agent.actor.n_inputs(), agent.log_std.len());
    mb.observations.clear();
    for &row in rows {
        mb.observations
            .extend_from_slice(&rollout.observations[row * obs_dim..(row + 1) * obs_dim]);
    }
    // Advantages normalised within the minibatch (torch's unbiased std + 1e-8).
    let adv: Vec<f32> = rows.iter().map(|&r| rollout.advantages[r]).collect();
    let mean = adv.iter().sum::<f32>() / m as f32;
    let std = (adv.iter().map(|a| (a - mean).powi(2)).sum::<f32>() / (m - 1) as f32).sqrt();
    let adv: Vec<f32> = adv.iter().map(|a| (a - mean) / (std + 1e-8)).collect();

    let mirror = config.active_mirror();
    if mirror.is_some() {
        mb.actor_input.clear();
        mb.actor_input.extend_from_slice(&mb.observations);
        for &row in rows {
            mb.actor_input
                .extend_from_slice(&rollout.mirrored[row * obs_dim..(row + 1) * obs_dim]);
        }
    }
    let (input, actor_rows) = match mirror {
        Some(_) => (&mb.actor_input, 2 * m),
        None => (&mb.observations, m),
    };
    let means = agent
        .actor
        .forward(input, actor_rows, &mut mb.actor_tape)
        .to_vec();
    let inv_var: Vec<f32> = agent.log_std.iter().map(|s| (-2.0 * s).exp()).collect();
    let mut stats = UpdateStats::default();
    mb.d_mean.resize(m * act_dim, 0.0);
    let mut d_log_std = vec![0.0f32; act_dim];
    let n = m as f32;
    for (k, &row) in rows.iter().enumerate() {
        let mu = &means[k * act_dim..(k + 1) * act_dim];
        let action = &rollout.actions[row * act_dim..(row + 1) * act_dim];
        let log_ratio = agent.log_prob(mu, action) - rollout.log_probs[row];
        let ratio = log_ratio.exp();
        let clipped = ratio.clamp(1.0 - config.clip_coef, 1.0 + config.clip_coef);
        // max(-A r, -A clip(r)): the gradient flows only where the
        // unclipped term is the larger (where both are equal it is the same).
        let (unclipped_loss, clipped_loss) = (-adv[k] * ratio, -adv[k] * clipped);
        stats.policy_loss += f64::from(unclipped_loss.max(clipped_loss)) / m as f64;
        let d_log_prob = if unclipped_loss >= clipped_loss {
            -adv[k] * ratio / n
        } else {
            0.0
        };
        for j in 0..act_dim {
            let diff = action[j] - mu[j];
            mb.d_mean[k * act_dim + j] = d_log_prob * diff * inv_var[j];
            d_log_std[j] += d_log_prob * (diff * diff * inv_var[j] - 1.0);
        }
        stats.approx_kl += f64::from((ratio - 1.0) - log_ratio) / m as f64;
        if (ratio - 1.0).abs() > config.clip_coef {
            stats.clipfrac += 1.0 / m as f64;
        }
    }
    // The entropy bonus: -ent_coef · H, and ∂H/∂log_std = 1.
    d_log_std.iter_mut().for_each(|g| *g -= config.ent_coef);
    if let Some(mirror) = mirror {
        stats.mirror_loss = mirror_loss_and_grad(&mirror.action, config.mirror_coef, &means, m, mb);
    }
    stats.value_loss = value_loss_and_grad(agent, config, rollout, rows, mb);
    let loss = stats.policy_loss
        + f64::from(config.vf_coef) * stats.value_loss
        + f64::from(config.mirror_coef) * stats.mirror_loss;
    if !loss.is_finite() {
        let what = format!(
            "the loss (policy {}, value {})",
            stats.policy_loss, stats.value_loss
        );
        return Err(LearnError::Diverged {
            learner: "ppo",
            step,
            what,
        });
    }
    apply_gradients(agent, config, mb, &d_log_std, mirror.is_some());
    Ok(stats)
}

/// `mean_j (μ(s) - M_a μ(M_s s))_j²` over the minibatch's `m` rows, where
/// `means` holds the actor's means of the rows and then of their mirror images;
/// `coef ·` its gradient added to `mb.d_mean` (which it extends to the images'
/// rows).
fn mirror_loss_and_grad(
    action_map: &[(usize, f32)],
    coef: f32,
    means: &[f32],
    m: usize,
    mb: &mut Minibatch,
) -> f64 {
    let act_dim = action_map.len();
    let (own, images) = means.split_at(m * act_dim);
    mb.d_mean.resize(2 * m * act_dim, 0.0);
    let (d_own, d_images) = mb.d_mean.split_at_mut(m * act_dim);
    d_images.fill(0.0);
    let n = (m * act_dim) as f32;
    let mut loss = 0.0;
    for k in 0..m {
        let (mu, image) = (
            &own[k * act_dim..(k + 1) * act_dim],
            &images[k * act_dim..(k + 1) * act_dim],
        );
        for (j, &(from, sign)) in action_map.iter().enumerate() {
            // The image's action, mirrored back: what the policy would do here
            // by its mirror image.
            let r = mu[j] - sign * image[from];
            loss += f64::from(r * r) / f64::from(n);
            let d = 2.0 * coef * r / n;
            d_own[k * act_dim + j] += d;
            d_images[k * act_dim + from] -= d * sign;
        }
    }
    loss
}

/// `½ mean(max((v - R)², (V_old + clip(v - V_old, ±ε) - R)²))` (or the
/// unclipped form), with `vf_coef · ∂/∂v` left in `mb.d_value`.
fn value_loss_and_grad(
    agent: &Agent,
    config: &PpoConfig,
    rollout: &Rollout,
    rows: &[usize],
    mb: &mut Minibatch,
) -> f64 {
    let m = rows.len();
    let values = agent
        .critic
        .forward(&mb.observations, m, &mut mb.critic_tape);
    let scale = config.vf_coef / m as f32;
    mb.d_value.resize(m, 0.0);
    let mut loss = 0.0;
    for (k, &row) in rows.iter().enumerate() {
        let (v, target, old) = (values[k], rollout.returns[row], rollout.values[row]);
        let unclipped = (v - target).powi(2);
        let (l, d) = if config.clip_value_loss {
            let delta = v - old;
            let v_clipped = old + delta.clamp(-config.clip_coef, config.clip_coef);
            let clipped = (v_clipped - target).powi(2);
            // The clipped term can only be the larger once `v` has left
            // `V_old ± ε`, where it no longer depends on `v`.
            if unclipped >= clipped {
                (unclipped, v - target)
            } else {
                (clipped, 0.0)
            }
        } else {
            (unclipped, v - target)
        };
        loss += 0.5 * f64::from(l) / m as f64;
        mb.d_value[k] = scale * d;
    }
    loss
}

/// Backpropagates (the actor over the minibatch and its mirror images when
/// `mirrored`), clips the joint gradient norm (actor, log-std and critic
/// together, as CleanRL clips the agent's parameters), and steps Adam.
fn apply_gradients(
    agent: &mut Agent,
    config: &PpoConfig,
    mb: &mut Minibatch,
    d_log_std: &[f32],
    mirrored: bool,
) {
    let (na, ns) = (agent.actor.params().len(), d_log_std.len());
    mb.grads.resize(na + ns + agent.critic.params().len(), 0.0);
    let (actor_grads, rest) = mb.grads.split_at_mut(na);
    let (log_std_grads, critic_grads) = rest.split_at_mut(ns);
    let input = if mirrored {
        &mb.actor_input
    } else {
        &mb.observations
    };
    agent
        .actor
        .backward(input, &mut mb.actor_tape, &mb.d_mean, actor_grads);
    log_std_grads.copy_from_slice(d_log_std);
    agent.critic.backward(
        &mb.observations,
        &mut mb.critic_tape,
        &mb.d_value,
        critic_grads,
    );
    clip_grad_norm(&mut mb.grads, config.max_grad_norm);
    let (actor_grads, rest) = mb.grads.split_at(na);
    let (log_std_grads, critic_grads) = rest.split_at(ns);
    agent.actor_opt.step(agent.actor.params_mut(), actor_grads);
    agent.log_std_opt.step(&mut agent.log_std, log_std_grads);
    agent
        .critic_opt
        .step(agent.critic.params_mut(), critic_grads);
}
