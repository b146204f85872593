//! Pendulum-v1 with Gymnasium's dynamics and limits: the continuous-action
//! reference task.
//!
//! The inverted pendulum swing-up of Gymnasium's `classic_control/pendulum.py`
//! (semi-implicit Euler, `dt` 0.05 s, g = 10 m/s², m = l = 1), so that a
//! continuous learner's returns compare with the field's: a random policy
//! scores about -1 200 over the 200 steps of an episode, a learned swing-up
//! -150 to -200.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::env::check_finite;
use crate::{BoxSpace, Env, EnvError, EnvId, Reward, Step, TimeLimit};

/// Gravity (m/s²), Gymnasium's default `g`.
const GRAVITY: f64 = 10.0;
/// Pendulum mass (kg).
const MASS: f64 = 1.0;
/// Pendulum length (m).
const LENGTH: f64 = 1.0;
/// Integration step (s).
const DT: f64 = 0.05;
/// The angular velocity is clipped to ± this (rad/s).
pub const MAX_SPEED: f64 = 8.0;
/// The torque's bound (N·m): the action space is `[-2, 2]`.
pub const MAX_TORQUE: f32 = 2.0;
/// Pendulum-v1's time limit (steps).
pub const MAX_EPISODE_STEPS: u32 = 200;

/// The info of a Pendulum step: the full-precision state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PendulumInfo {
    /// `[theta (rad, 0 upright), theta_dot (rad/s)]` in `f64`.
    pub state: [f64; 2],
}

/// The pendulum task without its time limit; see [`pendulum_v1`] for the
/// registered `Pendulum-v1` (this task in a 200-step [`TimeLimit`]).
///
/// Observation: `[cos θ, sin θ, θ̇]` (θ from upright, rad/s). Action: one torque
/// in `[-2, 2]` N·m. Reward: the term `cost`, `-(θ² + 0.1 θ̇² + 0.001 u²)` with θ
/// normalised to `[-π, π)`. Never terminated; reset draws θ in `[-π, π]` and
/// θ̇ in `[-1, 1]`.
///
/// Deviation from Gymnasium: an action outside `[-2, 2]` (or a NaN) is refused
/// with [`EnvError::ActionOutsideBox`] rather than clipped, as the contract
/// asks of every box environment; a learner clips its Gaussian draws itself
/// ([`BoxSpace::clip`]). `reset(None)` before any seed uses seed 0.
#[derive(Debug, Clone)]
pub struct Pendulum {
    id: EnvId,
    observations: BoxSpace,
    actions: BoxSpace,
    state: [f64; 2],
    rng: ChaCha8Rng,
    running: bool,
}

/// `Pendulum-v1`: the pendulum truncated at 200 steps.
pub fn pendulum_v1() -> TimeLimit<Pendulum> {
    TimeLimit::new(Pendulum::new(), MAX_EPISODE_STEPS)
}

impl Default for Pendulum {
    fn default() -> Self {
        Self::new()
    }
}

/// `angle` wrapped into `[-π, π)`, as Gymnasium's `angle_normalize`.
fn angle_normalize(angle: f64) -> f64 {
    use std::f64::consts::PI;
    (angle + PI).rem_euclid(2.0 * PI) - PI
}

impl Pendulum {
    /// A pendulum waiting for its first `reset`.
    pub fn new() -> Self {
        let max_speed = MAX_SPEED as f32;
        Self {
            id: EnvId::new("Pendulum", 1),
            observations: BoxSpace::new(vec![-1.0, -1.0, -max_speed], vec![1.0, 1.0, max_speed]),
            actions: BoxSpace::new(vec![-MAX_TORQUE], vec![MAX_TORQUE]),
            state: [0.0; 2],
            rng: ChaCha8Rng::seed_from_u64(0),
            running: false,
        }
    }

    fn observation(&self) -> Vec<f32> {
        let [theta, theta_dot] = self.state;
        vec![theta.cos() as f32, theta.sin() as f32, theta_dot as f32]
    }
}

impl Env for Pendulum {
    type Info = PendulumInfo;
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
        use std::f64::consts::PI;
        self.state = [
            self.rng.random_range(-PI..=PI),
            self.rng.random_range(-1.0..=1.0),
        ];
        self.running = true;
        Ok(self.observation())
    }

    fn step(&mut self, action: Vec<f32>) -> Result<Step<PendulumInfo>, EnvError> {
        self.actions.check_action(&action)?;
        if !self.running {
            return Err(EnvError::NeedsReset {
                id: self.id.clone(),
            });
        }
        let u = f64::from(action[0]);
        let [theta, theta_dot] = self.state;
        let cost = angle_normalize(theta).powi(2) + 0.1 * theta_dot.powi(2) + 0.001 * u * u;
        // Semi-implicit Euler: the new velocity moves the angle.
        let accel =
            3.0 * GRAVITY / (2.0 * LENGTH) * theta.sin() + 3.0 / (MASS * LENGTH * LENGTH) * u;
        let new_theta_dot = (theta_dot + accel * DT).clamp(-MAX_SPEED, MAX_SPEED);
        self.state = [theta + new_theta_dot * DT, new_theta_dot];
        let observation = self.observation();
        check_finite(&self.id, &observation)?;
        Ok(Step {
            observation,
            reward: Reward::new().with("cost", -cost as f32),
            terminated: false,
            truncated: false,
            info: PendulumInfo { state: self.state },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One step from a known state against Gymnasium's equations written out.
    #[test]
    fn one_step_matches_gymnasiums_equations() {
        let mut env = Pendulum::new();
        env.reset(Some(1)).unwrap();
        env.state = [0.5, -0.25];
        let step = env.step(vec![1.5]).unwrap();
        let accel = 15.0 * 0.5f64.sin() + 3.0 * 1.5;
        let theta_dot = -0.25 + accel * 0.05;
        assert_eq!(step.info.state, [0.5 + theta_dot * 0.05, theta_dot]);
        let cost = 0.25 + 0.1 * 0.0625 + 0.001 * 2.25;
        assert_eq!(step.reward.total(), -cost as f32);
        assert!(!step.terminated && !step.truncated);
    }

    #[test]
    fn the_speed_is_clipped_and_angles_wrap() {
        let mut env = Pendulum::new();
        env.reset(Some(2)).unwrap();
        env.state = [std::f64::consts::FRAC_PI_2, 7.9];
        let step = env.step(vec![2.0]).unwrap();
        assert_eq!(step.info.state[1], MAX_SPEED);
        assert!(
            (angle_normalize(3.5 * std::f64::consts::PI) + 0.5 * std::f64::consts::PI).abs()
                < 1e-12
        );
    }

    #[test]
    fn an_action_outside_the_torque_range_is_refused_and_changes_nothing() {
        let mut env = Pendulum::new();
        env.reset(Some(3)).unwrap();
        let before = env.state;
        let err = env.step(vec![2.5]).unwrap_err();
        assert!(
            matches!(err, EnvError::ActionOutsideBox { index: 0, .. }),
            "{err}"
        );
        assert_eq!(env.state, before);
    }

    /// Random torques score near Gymnasium's published -1 200 an episode.
    #[test]
    fn random_play_scores_like_gymnasiums_random_policy() {
        let mut env = pendulum_v1();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let episodes = 50;
        let mut total = 0.0f64;
        for e in 0..episodes {
            env.reset(Some(e)).unwrap();
            loop {
                let u = rng.random_range(-MAX_TORQUE..=MAX_TORQUE);
                let s = env.step(vec![u]).unwrap();
                total += f64::from(s.reward.total());
                if s.done() {
                    break;
                }
            }
        }
        let mean = total / episodes as f64;
        assert!(
            (-1500.0..-900.0).contains(&mean),
            "random policy scored {mean}"
        );
    }
}
