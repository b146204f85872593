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
//! * [`cem`]: the cross-entropy method over a small network, the reference
//!   learner of box action spaces.
//! * [`ppo`]: proximal policy optimisation with a Gaussian policy for box
//!   action spaces, after CleanRL's `ppo_continuous_action.py`: parallel
//!   environments on rayon, GAE, clipped surrogate and value losses,
//!   normalised observations and rewards, exact resume at episode-sync
//!   boundaries.
//! * [`Learner`] and [`Policy`]: the algorithm and the policy it learned as a
//!   level runner drives them, generic over the environment's action space
//!   ([`open_learner`] by the preset's [`LearnerConfig`], refused where the
//!   learner does not fit the space); [`BoxPolicy`], the one saved form of a
//!   box action space's policy whatever learned it.
//! * [`derive_seed`]: one root seed per run, every random stream derived from
//!   it by label.

mod box_policy;
pub mod cem;
pub mod dqn;
mod error;
mod learner;
pub mod nn;
pub mod ppo;
mod store;
pub mod supervised;

pub use box_policy::{BOX_POLICY_FORMAT, BoxPolicy, OBS_CLIP, ObsNormalizer};
pub use error::{LearnError, NnError};
/// The seed derivation every crate shares (its home is `gait-env`).
pub use gait_env::{derive_rng, derive_seed, derive_seed_indexed};
pub use learner::{
    Learner, LearnerConfig, LearnerKind, OpenLearner, Policy, Trained, open_learner,
};
