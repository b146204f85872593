//! Classic control tasks, used as sanity checks of the learning code.

mod cartpole;

pub use cartpole::{CartPole, CartPoleInfo, cartpole_v1};
