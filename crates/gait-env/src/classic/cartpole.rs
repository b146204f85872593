//! CartPole-v1 with Gymnasium's classic dynamics and limits.
//!
//! The cart-pole of Barto, Sutton and Anderson (1983), exactly as Gymnasium's
//! `classic_control/cartpole.py` integrates it (explicit Euler, `tau` 0.02 s),
//! so that learning results compare with the field's published numbers.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::env::check_finite;
use crate::{ActionSpace, BoxSpace, Discrete, Env, EnvError, EnvId, Reward, Step, TimeLimit};

/// Gravity (m/s²).
const GRAVITY: f64 = 9.8;
/// Cart mass (kg).
const MASS_CART: f64 = 1.0;
/// Pole mass (kg).
const MASS_POLE: f64 = 0.1;
/// Half the pole's length (m), as Gymnasium names it `length`.
const HALF_LENGTH: f64 = 0.5;
/// Magnitude of the push (N).
const FORCE_MAG: f64 = 10.0;
/// Integration step (s).
const TAU: f64 = 0.02;
/// The episode terminates when |x| exceeds this (m).
pub const X_THRESHOLD: f64 = 2.4;
/// The episode terminates when |theta| exceeds 12 degrees (rad).
pub const THETA_THRESHOLD_RAD: f64 = 12.0 * 2.0 * std::f64::consts::PI / 360.0;
/// Reset draws each state component uniformly in `[-RESET_BOUND, RESET_BOUND]`.
pub(crate) const RESET_BOUND: f64 = 0.05;
/// CartPole-v1's time limit (steps).
pub const MAX_EPISODE_STEPS: u32 = 500;

/// The info of a CartPole step: the full-precision state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CartPoleInfo {
    /// `[x (m), x_dot (m/s), theta (rad), theta_dot (rad/s)]` in `f64`.
    pub state: [f64; 4],
}

/// The cart-pole task without its time limit; see [`cartpole_v1`] for the
/// registered `CartPole-v1` (this task wrapped in a 500-step [`TimeLimit`]).
///
/// Observation: `[x, x_dot, theta, theta_dot]` (m, m/s, rad, rad/s). Actions:
/// 0 pushes the cart left, 1 right. Reward: the term `alive`, 1 every step,
/// including the terminating one. Terminated when |x| > 2.4 m or |theta| > 12°.
///
/// Unlike Gymnasium, `reset(None)` before any seed uses seed 0, so that every
/// run is reproducible.
#[derive(Debug, Clone)]
pub struct CartPole {
    id: EnvId,
    space: BoxSpace,
    actions: Discrete,
    state: [f64; 4],
    rng: ChaCha8Rng,
    running: bool,
}

/// `CartPole-v1`: the cart-pole task truncated at 500 steps.
pub fn cartpole_v1() -> TimeLimit<CartPole> {
    TimeLimit::new(CartPole::new(), MAX_EPISODE_STEPS)
}

impl Default for CartPole {
    fn default() -> Self {
        Self::new()
    }
}

impl CartPole {
    /// A cart-pole waiting for its first `reset`.
    pub fn new() -> Self {
        Self {
            id: EnvId::new("CartPole", 1),
            space: Self::observation_box(),
            actions: Discrete::new(2),
            state: [0.0; 4],
            rng: ChaCha8Rng::seed_from_u64(0),
            running: false,
        }
    }

    fn observation(&self) -> Vec<f32> {
        self.state.iter().map(|&v| v as f32).collect()
    }

    /// One Euler step of the cart-pole equations of motion under `force` (N).
    fn integrate(&mut self, force: f64) {
        self.state = step_dynamics(self.state, force);
    }

    /// The observation space of every cart-pole: twice the thresholds (so that
    /// the terminating observation is still inside), velocities unbounded.
    pub(crate) fn observation_box() -> BoxSpace {
        let high = vec![
            (2.0 * X_THRESHOLD) as f32,
            f32::INFINITY,
            (2.0 * THETA_THRESHOLD_RAD) as f32,
            f32::INFINITY,
        ];
        let low = high.iter().map(|h| -h).collect();
        BoxSpace::new(low, high)
    }
}

/// `state` after one Euler step of the cart-pole equations of motion under
/// `force` (N), Gymnasium's arithmetic; the discrete and the continuous
/// cart-pole share it, so that they agree to the bit.
pub(crate) fn step_dynamics(state: [f64; 4], force: f64) -> [f64; 4] {
    {
        let [x, x_dot, theta, theta_dot] = state;
        let total_mass = MASS_CART + MASS_POLE;
        let pole_mass_length = MASS_POLE * HALF_LENGTH;
        let (sin, cos) = theta.sin_cos();
        let temp = (force + pole_mass_length * theta_dot * theta_dot * sin) / total_mass;
        let theta_acc = (GRAVITY * sin - cos * temp)
            / (HALF_LENGTH * (4.0 / 3.0 - MASS_POLE * cos * cos / total_mass));
        let x_acc = temp - pole_mass_length * theta_acc * cos / total_mass;
        // Gymnasium's "euler" kinematics: positions use the old velocities.
        [
            x + TAU * x_dot,
            x_dot + TAU * x_acc,
            theta + TAU * theta_dot,
            theta_dot + TAU * theta_acc,
        ]
    }
}

impl Env for CartPole {
    type Info = CartPoleInfo;

    fn id(&self) -> &EnvId {
        &self.id
    }

    fn observation_space(&self) -> &BoxSpace {
        &self.space
    }

    type Space = Discrete;

    fn action_space(&self) -> &Discrete {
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

    fn step(&mut self, action: usize) -> Result<Step<CartPoleInfo>, EnvError> {
        self.actions.validate(&action, &self.actions.full_mask())?;
        if !self.running {
            return Err(EnvError::NeedsReset {
                id: self.id.clone(),
            });
        }
        self.integrate(if action == 1 { FORCE_MAG } else { -FORCE_MAG });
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
            info: CartPoleInfo { state: self.state },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One step from a known state, against the equations written out by hand
    /// (theta = 0, so sin = 0, cos = 1).
    #[test]
    fn one_step_from_upright_matches_the_equations() {
        let mut env = CartPole::new();
        env.reset(Some(1)).unwrap();
        env.state = [0.0, 0.0, 0.0, 0.0];
        let step = env.step(1).unwrap();
        let temp = 10.0 / 1.1;
        let theta_acc = -temp / (0.5 * (4.0 / 3.0 - 0.1 / 1.1));
        let x_acc = temp - 0.05 * theta_acc / 1.1;
        assert_eq!(step.info.state, [0.0, 0.02 * x_acc, 0.0, 0.02 * theta_acc]);
        assert!(!step.terminated);
    }

    #[test]
    fn always_pushing_right_terminates_on_the_angle() {
        let mut env = CartPole::new();
        env.reset(Some(3)).unwrap();
        let mut steps = 0;
        loop {
            steps += 1;
            let s = env.step(1).unwrap();
            if s.terminated {
                assert!(s.info.state[2].abs() > THETA_THRESHOLD_RAD);
                break;
            }
            assert!(steps < 100, "pushing one way must drop the pole quickly");
        }
        // Gymnasium's CartPole falls in about 8-10 steps under a constant push.
        assert!((7..=12).contains(&steps), "fell after {steps} steps");
        assert!(matches!(env.step(0), Err(EnvError::NeedsReset { .. })));
    }

    #[test]
    fn v1_truncates_at_500_steps() {
        let mut env = cartpole_v1();
        assert_eq!(env.max_episode_steps(), 500);
        env.reset(Some(0)).unwrap();
        // Keep the pole up long enough with a simple angle-feedback controller.
        let mut obs = env.reset(Some(0)).unwrap();
        for t in 1..=500 {
            let action = usize::from(obs[2] + 0.5 * obs[3] > 0.0);
            let s = env.step(action).unwrap();
            assert!(!s.terminated, "controller dropped the pole at step {t}");
            assert_eq!(s.truncated, t == 500);
            obs = s.observation;
        }
    }
}
