//! One gradient update of the DQN: TD targets from the configured bootstrap,
//! the loss on the chosen actions, backpropagation and an optimiser step.

use super::agent::Dqn;
use super::{DqnError, Loss};
use crate::nn::{Network, clip_grad_norm};

impl Dqn {
    /// One gradient update on a minibatch sampled from the replay memory
    /// (which must hold at least `batch_size` transitions); returns
    /// `(loss, mean Q(s, a) over the batch)`. [`super::train`] calls it; it is
    /// public for benchmarks and custom loops.
    pub fn update(&mut self) -> Result<(f32, f32), DqnError> {
        let c = &self.config;
        let (b, n, d) = (c.batch_size, self.replay.n_actions, self.replay.obs_dim);
        let s = &mut self.scratch;
        self.replay.sample(b, &mut self.replay_rng, &mut s.batch);

        // Q(s) and, when the online network is needed on s' (the paper's
        // bootstrap, Double DQN's argmax), Q(s') in one forward pass over the
        // 2b rows [s; s']: same parameters, half the per-call overhead.
        let online_on_next = self.target_network.is_none() || c.double_dqn;
        s.input.clear();
        s.input.extend_from_slice(&s.batch.observations);
        if online_on_next {
            s.input.extend_from_slice(&s.batch.next_observations);
        }
        let rows = if online_on_next { 2 * b } else { b };
        s.q.clear();
        s.q.extend_from_slice(self.q_network.forward(&s.input, rows, &mut s.tape));
        let (q_s, q_next_online) = s.q.split_at(b * n);

        // The bootstrap value of each next state: max over the Q-network itself
        // (paper), max over the target network, or the target network at the
        // online network's argmax (Double DQN, van Hasselt et al. 2016).
        let masks = c.mask_bootstrap.then_some(s.batch.next_masks.as_slice());
        let row_mask = |i: usize| masks.map(|m| &m[i * n..(i + 1) * n]);
        let next = &s.batch.next_observations;
        s.td_target.clear();
        match &self.target_network {
            None => {
                let values = (0..b).map(|i| masked_max(row(q_next_online, i, n), row_mask(i)));
                s.td_target.extend(values);
            }
            Some(target) => {
                let q_target = target.forward(next, b, &mut s.tape_target);
                for i in 0..b {
                    s.td_target.push(if c.double_dqn {
                        let best = masked_argmax(row(q_next_online, i, n), row_mask(i));
                        row(q_target, i, n)[best]
                    } else {
                        masked_max(row(q_target, i, n), row_mask(i))
                    });
                }
            }
        }
        let batch = &s.batch;
        for ((y, r), terminated) in s
            .td_target
            .iter_mut()
            .zip(&batch.rewards)
            .zip(&batch.terminated)
        {
            // Terminated: y = r. Otherwise (also truncated): y = r + gamma max Q(s').
            *y = r + c.gamma * (1.0 - terminated) * *y;
        }

        // dL/dQ on the chosen actions only (the paper's Y vector equals the
        // prediction elsewhere, so its error is zero there).
        s.d_output.clear();
        s.d_output.resize(b * n, 0.0);
        let scale = if c.loss == Loss::MseAllActions {
            (b * n) as f32
        } else {
            b as f32
        };
        let (mut loss, mut q_sum) = (0.0f32, 0.0f32);
        for (i, &y) in s.td_target.iter().enumerate() {
            let j = i * n + batch.actions[i];
            let td = q_s[j] - y;
            q_sum += q_s[j];
            let (l, g) = match c.loss {
                Loss::Mse | Loss::MseAllActions => (td * td, 2.0 * td),
                Loss::Huber if td.abs() <= c.huber_delta => (0.5 * td * td, td),
                Loss::Huber => {
                    let delta = c.huber_delta;
                    (delta * (td.abs() - 0.5 * delta), delta * td.signum())
                }
            };
            loss += l / scale;
            s.d_output[j] = g / scale;
        }
        if !loss.is_finite() {
            return Err(DqnError::Diverged {
                update: self.counters.updates,
                loss,
            });
        }

        // Backward through the rows of s only, clip, one optimiser step.
        s.tape.keep_rows(b);
        s.grads.resize(self.q_network.params().len(), 0.0);
        let input = &s.input[..b * d];
        self.q_network
            .backward(input, &mut s.tape, &s.d_output, &mut s.grads);
        if let Some(max_norm) = c.max_grad_norm {
            clip_grad_norm(&mut s.grads, max_norm);
        }
        self.optimizer.step(self.q_network.params_mut(), &s.grads);
        self.counters.updates += 1;
        Ok((loss, q_sum / b as f32))
    }
}

/// The index of the largest value among allowed entries (all entries if the
/// mask is absent or allows none); ties go to the lowest index.
pub(crate) fn masked_argmax(values: &[f32], mask: Option<&[bool]>) -> usize {
    let allowed = |i: usize| mask.is_none_or(|m| m[i]);
    let any = (0..values.len()).any(allowed);
    let mut best = None::<usize>;
    for (i, &v) in values.iter().enumerate() {
        if (!any || allowed(i)) && best.is_none_or(|b| v > values[b]) {
            best = Some(i);
        }
    }
    best.unwrap_or(0)
}

/// Row `i` of a row-major matrix with `n` columns.
fn row(q: &[f32], i: usize, n: usize) -> &[f32] {
    &q[i * n..(i + 1) * n]
}

fn masked_max(values: &[f32], mask: Option<&[bool]>) -> f32 {
    values[masked_argmax(values, mask)]
}
