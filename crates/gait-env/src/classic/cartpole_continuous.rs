//! ContinuousCartPole-v1: CartPole-v1's cart, pole, limits and reward, pushed
//! by a force the agent chooses in a box instead of a fixed ±10 N.
//!
//! The continuous sanity task of the box learners: the dynamics and the
//! termination are exactly [`super::CartPole`]'s (Gymnasium's
//! `classic_control/cartpole.py`, explicit Euler, `tau` 0.02 s), so a full
//! push of `+1` is bit for bit CartPole's action 1; the action `a` in
//! `[-1, 1]` is the force `10 a` N. Gymnasium registers no such task; the id
//! is ours.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::cartpole::{
    CartPole, MAX_EPISODE_STEPS, RESET_BOUND, THETA_THRESHOLD_RAD, X_THRESHOLD, step_dynamics,
};
use crate::env::check_finite;
use crate::{BoxSpace, Env, EnvError, EnvId, Reward, Step, TimeLimit};

/// The force of a full push, action 1 (N): CartPole's `force_mag`.
pub const MAX_FORCE: f64 = 10.0;

/// The info of a ContinuousCartPole step: the full-precision state and the
/// force applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuousCartPoleInfo {
    /// `[x (m), x_dot (m/s), theta (rad), theta_dot (rad/s)]` in `f64`.
    pub state: [f64; 4],
    /// The force applied this step (N).
    pub force: f64,
}

/// The cart-pole pushed by a chosen force, without its time limit; see
/// [`cartpole_continuous_v1`] for the registered `ContinuousCartPole-v1`.
///
/// Observation: `[x, x_dot, theta, theta_dot]` (m, m/s, rad, rad/s), as
/// CartPole's. Action: one value in `[-1, 1]`, the force in units of 10 N
/// (an action outside the box or a NaN is refused). Reward: the term `alive`,
/// 1 every step. Terminated when |x| > 2.4 m or |theta| > 12°.
#[derive(Debug, Clone)]
pub struct ContinuousCartPole {
    id: EnvId,
    observations: BoxSpace,
    actions: BoxSpace,
    state: [f64; 4],
    rng: ChaCha8Rng,
    running: bool,
}

/// `ContinuousCartPole-v1`: the task truncated at 500 steps, as CartPole-v1.
pub fn cartpole_continuous_v1() -> TimeLimit<ContinuousCartPole> {
    TimeLimit::new(ContinuousCartPole::new(), MAX_EPISODE_STEPS)
}

impl Default for ContinuousCartPole {
    fn default() -> Self {
        Self::new()
    }
}

impl ContinuousCartPole {
    /// A cart-pole waiting for its first `reset` (`reset(None)` then uses seed 0).
    pub fn new() -> Self {
        Self {
            id: EnvId::new("ContinuousCartPole", 1),
            observations: CartPole::observation_box(),
            actions: BoxSpace::new(vec![-1.0], vec![1.0]),
            state: [0.0; 4],
            rng: ChaCha8Rng::seed_from_u64(0),
            running: false,
        }
    }

    fn observation(&self) -> Vec<f32> {
        self.state.iter().map(|&v| v as f32).collect()
    }

    /// One Euler step under `force` (N): CartPole's own dynamics.
    fn integrate(&mut self, force: f64) {
        self.state = step_dynamics(self.state, force);
    }
}

impl Env for ContinuousCartPole {
    type Info = ContinuousCartPoleInfo;
    type Space = BoxSpace;

    fn id(&self) -> &EnvId {
        &self.id
    }

    fn observation_space(&self) -> &BoxSpace {
        &self.observations
    }

    fn action_space(&self) -> &BoxSpace {
        &self.actions
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f32>, EnvError> {
        if let Some(seed) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
        }
        for v in &mut self.state {
            *v = self.rng.random_range(-RESET_BOUND..=RESET_BOUND);
        }
        self.running = true;
        Ok(self.observation())
    }

    fn step(&mut self, action: Vec<f32>) -> Result<Step<ContinuousCartPoleInfo>, EnvError> {
        self.actions.check_action(&action)?;
        if !self.running {
            return Err(EnvError::NeedsReset {
                id: self.id.clone(),
            });
        }
        let force = MAX_FORCE * f64::from(action[0]);
        self.integrate(force);
        let observation = self.observation();
        check_finite(&self.id, &observation)?;
        let [x, _, theta, _] = self.state;
        let terminated = !(-X_THRESHOLD..=X_THRESHOLD).contains(&x)
            || !(-THETA_THRESHOLD_RAD..=THETA_THRESHOLD_RAD).contains(&theta);
        self.running = !terminated;
        Ok(Step {
            observation,
            reward: Reward::new().with("alive", 1.0),
            terminated,
            truncated: false,
            info: ContinuousCartPoleInfo {
                state: self.state,
                force,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check_env;
    use crate::classic::CartPole;

    /// A push of +1 (-1) is CartPole's action 1 (0), to the bit, all episode.
    #[test]
    fn a_full_push_is_cartpoles_action_one() {
        let mut discrete = CartPole::new();
        let mut continuous = ContinuousCartPole::new();
        let first = discrete.reset(Some(11)).unwrap();
        assert_eq!(first, continuous.reset(Some(11)).unwrap());
        for t in 0.. {
            let push_right = t % 3 != 0;
            let d = discrete.step(usize::from(push_right)).unwrap();
            let c = continuous
                .step(vec![if push_right { 1.0 } else { -1.0 }])
                .unwrap();
            assert_eq!(d.info.state, c.info.state, "step {t}");
            assert_eq!(d.terminated, c.terminated);
            if d.terminated {
                break;
            }
        }
    }

    #[test]
    fn a_half_push_moves_the_cart_half_as_fast_from_rest() {
        let mut env = ContinuousCartPole::new();
        env.reset(Some(1)).unwrap();
        env.state = [0.0; 4];
        let full = env.step(vec![1.0]).unwrap().info.state[1];
        env.state = [0.0; 4];
        let half = env.step(vec![0.5]).unwrap();
        assert_eq!(half.info.force, 5.0);
        assert!((half.info.state[1] - 0.5 * full).abs() < 1e-15);
    }

    #[test]
    fn passes_check_env_and_refuses_a_force_past_the_box() {
        let report = check_env(&mut cartpole_continuous_v1(), 3, 400).unwrap();
        assert!(
            report.episodes > 1,
            "random pushes must drop the pole: {report:?}"
        );
        let mut env = ContinuousCartPole::new();
        env.reset(Some(2)).unwrap();
        let before = env.state;
        let err = env.step(vec![1.5]).unwrap_err();
        assert!(
            matches!(err, EnvError::ActionOutsideBox { index: 0, .. }),
            "{err}"
        );
        assert_eq!(env.state, before);
    }

    #[test]
    fn v1_truncates_at_500_steps_under_a_feedback_controller() {
        let mut env = cartpole_continuous_v1();
        assert_eq!(env.id().to_string(), "ContinuousCartPole-v1");
        let mut obs = env.reset(Some(0)).unwrap();
        for t in 1..=500 {
            let a = (2.0 * obs[2] + 0.5 * obs[3] + 0.05 * obs[0] + 0.1 * obs[1]).clamp(-1.0, 1.0);
            let s = env.step(vec![a]).unwrap();
            assert!(!s.terminated, "controller dropped the pole at step {t}");
            assert_eq!(s.truncated, t == 500);
            obs = s.observation;
        }
    }
}
