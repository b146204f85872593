//! Classic control tasks, used as sanity checks of the learning code:
//! CartPole-v1 (discrete actions), ContinuousCartPole-v1 (the same cart-pole
//! pushed by a force in a box) and Pendulum-v1 (a box of one torque).

mod cartpole;
mod cartpole_continuous;
mod pendulum;

pub use cartpole::{CartPole, CartPoleInfo, cartpole_v1};
pub use cartpole_continuous::{ContinuousCartPole, ContinuousCartPoleInfo, cartpole_continuous_v1};
pub use pendulum::{Pendulum, PendulumInfo, pendulum_v1};
