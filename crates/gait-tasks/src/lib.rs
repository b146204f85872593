//! # gait-tasks: the paper's levels over the simulated robot
//!
//! The levels of Calvo et al. (2019), each a task over the simulator's sensors that
//! implements the [`gait_env::Env`] contract:
//!
//! - **base level** ([`BaseModules`], section 3.2): the joint-angle modules, a flexion
//!   and an extension of each controlled joint by a fixed step per call, masked at the
//!   joint's Table 1 limit;
//! - **level 1** ([`PoseEnv`], section 3.3): learn a pose, a joint configuration that
//!   puts the ZMP of one foot into one of 12 regions of its sole ([`PoseTarget`]);
//! - fall detection ([`FallDetection`], section 4.2.2): ground truth or a learned
//!   classifier of the 8 FSRs and the torso angles;
//! - [`PoseLibrary`]: the poses learned at level 1, the actions of level 2;
//! - **level 2** ([`WalkEnv`], section 3.4): cover 8 cm as a sequence of poses,
//!   without falling and without turning more than 10 degrees.
//!
//! The simulator knows nothing of rewards; the environments here own time (the
//! module time, the settle time) and the reward terms (`goal`, `fall`).

mod base;
mod error;
mod fall;
mod library;
mod pose;
mod walk;

/// A simulator failure as the contract's error, naming the environment.
fn backend(id: &gait_env::EnvId, e: impl std::fmt::Display) -> gait_env::EnvError {
    gait_env::EnvError::Backend {
        id: id.clone(),
        message: e.to_string(),
    }
}

pub use base::{BaseModule, BaseModules};
pub use error::TaskError;
pub use fall::{FallClassifier, FallDetection, fall_features};
pub use library::{LibraryError, LibraryPose, PoseLibrary};
pub use pose::{ExtraJoint, FootName, PoseEnv, PoseInfo, PoseRegion, PoseTarget, PoseTaskConfig};
pub use walk::{
    DistanceFrom, START_SETTLE_S, WalkEnv, WalkInfo, WalkTaskConfig, walk_observation,
    walk_state_joints,
};
