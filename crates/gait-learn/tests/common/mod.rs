//! Small environments for the DQN tests.
#![allow(dead_code)]

use gait_env::{ActionMask, BoxSpace, Discrete, Env, EnvError, EnvId, Reward, Step};

/// One-step episodes: reward 1, then the episode ends by `terminated` or, if
/// `truncate` is set, only by truncation. The optimal Q-value is therefore
/// 1 when terminated and 1 / (1 - gamma) when truncated (bootstrapping).
#[derive(Clone)]
pub struct OneStep {
    id: EnvId,
    space: BoxSpace,
    pub truncate: bool,
}

impl OneStep {
    pub fn new(truncate: bool) -> Self {
        Self {
            id: EnvId::new("OneStep", 0),
            space: BoxSpace::new(vec![0.0], vec![1.0]),
            truncate,
        }
    }
}

impl Env for OneStep {
    type Info = ();
    fn id(&self) -> &EnvId {
        &self.id
    }
    fn observation_space(&self) -> &BoxSpace {
        &self.space
    }
    type Space = Discrete;
    fn action_space(&self) -> &Discrete {
        const SPACE: Discrete = Discrete::new(2);
        &SPACE
    }
    fn action_mask(&self) -> ActionMask {
        ActionMask::all(2)
    }
    fn reset(&mut self, _seed: Option<u64>) -> Result<Vec<f32>, EnvError> {
        Ok(vec![0.5])
    }
    fn step(&mut self, action: usize) -> Result<Step<()>, EnvError> {
        if action >= 2 {
            return Err(EnvError::ActionOutOfRange {
                action,
                n_actions: 2,
            });
        }
        Ok(Step {
            observation: vec![0.5],
            reward: Reward::new().with("goal", 1.0),
            terminated: !self.truncate,
            truncated: self.truncate,
            info: (),
        })
    }
}

/// A level-1-sized task: 4 observations, 20 actions, each action `a` moves
/// joint `a / 2` up or down by one unit inside [-3, 3]; actions that would
/// leave the range are masked. Goal: joint 0 at +3 (reward `goal` 10,
/// terminated); every step costs `time` -0.1.
#[derive(Clone)]
pub struct Joints {
    id: EnvId,
    space: BoxSpace,
    pos: [i32; 10],
    rng: u64,
}

impl Joints {
    pub fn new() -> Self {
        Self {
            id: EnvId::new("Joints", 0),
            space: BoxSpace::new(vec![-3.0; 4], vec![3.0; 4]),
            pos: [0; 10],
            rng: 0,
        }
    }
}

impl Env for Joints {
    type Info = ();
    fn id(&self) -> &EnvId {
        &self.id
    }
    fn observation_space(&self) -> &BoxSpace {
        &self.space
    }
    type Space = Discrete;
    fn action_space(&self) -> &Discrete {
        const SPACE: Discrete = Discrete::new(20);
        &SPACE
    }
    fn action_mask(&self) -> ActionMask {
        let allowed = (0..20).map(|a| {
            let p = self.pos[a / 2];
            if a.is_multiple_of(2) { p < 3 } else { p > -3 }
        });
        ActionMask::from_allowed(allowed.collect())
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f32>, EnvError> {
        if let Some(seed) = seed {
            self.rng = seed;
        }
        // A tiny LCG: the start position depends on the seed.
        self.rng = self
            .rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.pos = [0; 10];
        self.pos[0] = ((self.rng >> 33) % 5) as i32 - 2;
        Ok(self.observation())
    }
    fn step(&mut self, action: usize) -> Result<Step<()>, EnvError> {
        if action >= 20 {
            return Err(EnvError::ActionOutOfRange {
                action,
                n_actions: 20,
            });
        }
        if !self.action_mask().is_allowed(action) {
            return Err(EnvError::MaskedAction { action });
        }
        self.pos[action / 2] += if action.is_multiple_of(2) { 1 } else { -1 };
        let goal = self.pos[0] == 3;
        Ok(Step {
            observation: self.observation(),
            reward: Reward::new()
                .with("goal", if goal { 10.0 } else { 0.0 })
                .with("time", -0.1),
            terminated: goal,
            truncated: false,
            info: (),
        })
    }
}

impl Joints {
    fn observation(&self) -> Vec<f32> {
        self.pos[..4].iter().map(|&p| p as f32).collect()
    }
}
