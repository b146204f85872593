//! The replay memory: a ring of the most recent transitions.

use rand::Rng;

/// One stored transition `(s, a, r, s', terminated, mask(s'))`.
#[derive(Debug, Clone, PartialEq)]
pub struct Transition<'a> {
    /// The observation before the action.
    pub observation: &'a [f32],
    /// The action taken.
    pub action: usize,
    /// The summed reward.
    pub reward: f32,
    /// The observation after the action (the real one, also on truncation).
    pub next_observation: &'a [f32],
    /// Whether the task ended: no bootstrap from `next_observation`.
    pub terminated: bool,
    /// The actions allowed in `next_observation`.
    pub next_mask: &'a [bool],
}

/// A ring buffer of transitions in flat arrays (one row per slot), so that a
/// checkpoint saves it as a few tensors.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayBuffer {
    /// Slots (transitions).
    pub capacity: usize,
    /// Values per observation.
    pub obs_dim: usize,
    /// Actions per mask.
    pub n_actions: usize,
    /// Filled slots.
    pub len: usize,
    /// The slot the next transition goes to.
    pub next: usize,
    pub(crate) observations: Vec<f32>,
    pub(crate) next_observations: Vec<f32>,
    pub(crate) actions: Vec<u32>,
    pub(crate) rewards: Vec<f32>,
    pub(crate) terminated: Vec<u8>,
    pub(crate) next_masks: Vec<u8>,
}

/// A sampled minibatch in flat row-major arrays.
#[derive(Debug, Clone, Default)]
pub struct Batch {
    /// `batch x obs_dim` observations.
    pub observations: Vec<f32>,
    /// `batch x obs_dim` next observations.
    pub next_observations: Vec<f32>,
    /// Actions.
    pub actions: Vec<usize>,
    /// Rewards.
    pub rewards: Vec<f32>,
    /// 1 where terminated, else 0.
    pub terminated: Vec<f32>,
    /// `batch x n_actions` masks of the next state.
    pub next_masks: Vec<bool>,
}

impl ReplayBuffer {
    /// An empty ring of `capacity` slots.
    pub fn new(capacity: usize, obs_dim: usize, n_actions: usize) -> Self {
        Self {
            capacity,
            obs_dim,
            n_actions,
            len: 0,
            next: 0,
            observations: vec![0.0; capacity * obs_dim],
            next_observations: vec![0.0; capacity * obs_dim],
            actions: vec![0; capacity],
            rewards: vec![0.0; capacity],
            terminated: vec![0; capacity],
            next_masks: vec![0; capacity * n_actions],
        }
    }

    /// Stores a transition, overwriting the oldest when full.
    pub fn push(&mut self, t: &Transition<'_>) {
        let (i, d, n) = (self.next, self.obs_dim, self.n_actions);
        self.observations[i * d..(i + 1) * d].copy_from_slice(t.observation);
        self.next_observations[i * d..(i + 1) * d].copy_from_slice(t.next_observation);
        self.actions[i] = t.action as u32;
        self.rewards[i] = t.reward;
        self.terminated[i] = u8::from(t.terminated);
        for (slot, &allowed) in self.next_masks[i * n..(i + 1) * n]
            .iter_mut()
            .zip(t.next_mask)
        {
            *slot = u8::from(allowed);
        }
        self.next = (self.next + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// Samples `size` distinct slots uniformly (Python's `random.sample`, as
    /// the paper) into `batch`. Needs `size <= len`.
    pub fn sample(&self, size: usize, rng: &mut impl Rng, batch: &mut Batch) {
        assert!(
            size <= self.len,
            "sampling {size} from {} transitions",
            self.len
        );
        let (d, n) = (self.obs_dim, self.n_actions);
        batch.observations.clear();
        batch.next_observations.clear();
        batch.actions.clear();
        batch.rewards.clear();
        batch.terminated.clear();
        batch.next_masks.clear();
        for i in rand::seq::index::sample(rng, self.len, size) {
            batch
                .observations
                .extend_from_slice(&self.observations[i * d..(i + 1) * d]);
            batch
                .next_observations
                .extend_from_slice(&self.next_observations[i * d..(i + 1) * d]);
            batch.actions.push(self.actions[i] as usize);
            batch.rewards.push(self.rewards[i]);
            batch.terminated.push(f32::from(self.terminated[i]));
            batch
                .next_masks
                .extend(self.next_masks[i * n..(i + 1) * n].iter().map(|&m| m != 0));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn push(buffer: &mut ReplayBuffer, x: f32) {
        buffer.push(&Transition {
            observation: &[x],
            action: 0,
            reward: x,
            next_observation: &[x + 1.0],
            terminated: false,
            next_mask: &[true],
        });
    }

    #[test]
    fn the_ring_keeps_the_most_recent_transitions() {
        let mut buffer = ReplayBuffer::new(3, 1, 1);
        for x in 0..5 {
            push(&mut buffer, x as f32);
        }
        assert_eq!(buffer.len, 3);
        let mut rewards = buffer.rewards.clone();
        rewards.sort_by(f32::total_cmp);
        assert_eq!(rewards, [2.0, 3.0, 4.0]);
    }

    #[test]
    fn a_full_sample_draws_every_slot_once() {
        let mut buffer = ReplayBuffer::new(60, 1, 1);
        for x in 0..60 {
            push(&mut buffer, x as f32);
        }
        let mut batch = Batch::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        buffer.sample(60, &mut rng, &mut batch);
        let mut seen = batch.rewards.clone();
        seen.sort_by(f32::total_cmp);
        assert_eq!(seen, (0..60).map(|x| x as f32).collect::<Vec<_>>());
        assert_eq!(batch.next_observations[0], batch.observations[0] + 1.0);
    }
}
