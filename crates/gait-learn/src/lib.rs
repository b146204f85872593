//! # gait-learn: networks and Q-learning for gaitlab
//!
//! * [`nn`]: a hand-written multi-layer perceptron ([`nn::Mlp`]) behind a small
//!   [`nn::Network`] trait, with backpropagation on `matrixmultiply`, a fast
//!   accurate `tanh`, Adam and RMSprop, and safetensors weights with a JSON
//!   config sidecar. The paper's three shapes are [`nn::MlpConfig::paper_pose`],
//!   [`nn::MlpConfig::paper_walk`] and [`nn::MlpConfig::paper_fall`].
//! * [`dqn`]: deep Q-learning over any [`gait_env::Env`]: the preset `paper`,
//!   exactly the Q-network algorithm of the paper's figure 15 (Calvo et al.,
//!   after the experience replay of Mnih et al. 2015, without a target
//!   network), and the preset `tuned`, a modern DQN (target network of Mnih et
//!   al. 2015, Double DQN of van Hasselt et al. 2016, Huber loss, gradient
//!   clipping, larger replay). The loop checkpoints atomically and resumes bit
//!   for bit; see `docs/dqn.md` for every implementation detail and deviation.
//! * [`supervised`]: minibatch fitting of an MLP on a loss (the fall module's
//!   binary cross-entropy).
//! * [`Learner`] and [`Policy`]: the algorithm and its greedy policy as a level
//!   runner drives them ([`open_learner`] by the preset's [`LearnerKind`]).
//! * [`derive_seed`]: one root seed per run, every random stream derived from
//!   it by label.

pub mod dqn;
mod error;
mod learner;
pub mod nn;
mod store;
pub mod supervised;

pub use error::NnError;
/// The seed derivation every crate shares (its home is `gait-env`).
pub use gait_env::{derive_rng, derive_seed, derive_seed_indexed};
pub use learner::{Learner, LearnerKind, Policy, Trained, open_learner};
