//! Deep Q-learning over any [`gait_env::Env`].
//!
//! Two presets of one [`DqnConfig`]:
//!
//! * [`DqnConfig::paper`]: the paper's figure 15. A 60-transition replay
//!   ring, minibatches of 30 once it is full, one update per step, target
//!   `r` on terminal steps and `r + 0.9 max_a' Q(s', a')` otherwise, computed
//!   by the Q-network itself (no target network), epsilon decaying to 0.
//! * [`DqnConfig::tuned`]: the DQN of Mnih et al. (2015, *Human-level control
//!   through deep reinforcement learning*) with a target network and Huber
//!   loss, plus Double DQN (van Hasselt, Guez and Silver 2016, *Deep
//!   reinforcement learning with double Q-learning*), gradient clipping, a
//!   larger replay, learning starts and a linear epsilon schedule.
//!
//! [`train`] is the loop; [`run`] drives a run directory (metrics,
//! checkpoint, exact resume); [`train_many`] runs seeds in parallel;
//! [`GreedyPolicy`] evaluates, saves and loads a trained network.

mod agent;
mod checkpoint;
mod config;
mod error;
mod metrics;
mod policy;
mod replay;
mod run;
mod train;
mod update;

pub use agent::{Counters, Dqn};
pub use checkpoint::CHECKPOINT_FILE;
pub use config::{DqnConfig, EpsilonSchedule, Loss, QNetworkConfig, TargetNetwork};
pub use error::{DqnError, ResumeMismatch};
pub use metrics::METRICS_FILE;
pub use policy::GreedyPolicy;
pub use replay::{Batch, ReplayBuffer, Transition};
pub use run::{CONFIG_FILE, run, train_many};
pub use train::{Outcome, TrainControl, train};
