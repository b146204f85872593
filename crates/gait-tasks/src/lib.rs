//! # gait-tasks: the paper's levels over the simulated robot
//!
//! The levels of Calvo et al. (2019), each a task over the simulator's sensors that
//! implements the [`gait_env::Env`] contract:
//!
//! - **base level** ([`BaseModules`], section 3.2): the joint-angle modules, a flexion
//!   and an extension of each controlled joint by a fixed step per call, masked at the
//!   joint's Table 1 limit;
//! - **level 1** ([`PoseEnv`], section 3.3): learn a pose, a joint configuration that
//!   puts the ZMP of one foot into one of 12 regions of its sole ([`PoseTarget`]), and
//!   beyond the paper 8 stepping poses with the other foot unloaded, lifted, ahead
//!   or behind ([`StepGoal`]);
//! - fall detection ([`FallDetection`], section 4.2.2): ground truth or a learned
//!   classifier of the 8 FSRs and the torso angles;
//! - [`PoseLibrary`]: the poses learned at level 1, the actions of level 2;
//! - **level 2** ([`WalkEnv`], section 3.4): cover 8 cm as a sequence of poses,
//!   without falling and without turning more than 10 degrees; beyond the paper, a
//!   course of metres by odometry with an observation that holds no distance;
//! - **level 3** ([`GotoEnv`], the paper's "tasks"): reach a marker and face a
//!   heading by a sequence of activities, each run by a learned walker ([`Walker`]);
//! - beyond the paper, **a walk by continuous control** ([`JointWalkEnv`],
//!   `NaoJointWalk-v2`, [`joint_walk_v2`]): one target offset in [-1, 1] per motorised
//!   leg joint every 20 ms, observed through the robot's own sensors and a phase
//!   clock, paid for tracking a forward speed (B-Human's learned walk, MuJoCo
//!   Playground's OP3 joystick).
//!
//! The simulator knows nothing of rewards; the environments here own time (the
//! module time, the settle time) and the reward terms (`goal`, `fall`).

pub mod activity;
mod base;
mod error;
mod fall;
mod gesture;
pub mod goto;
pub mod joint_walk;
mod library;
mod pose;
mod side;
mod stepping;
mod walk;
mod walker;

/// A simulator failure as the contract's error, naming the environment.
fn backend(id: &gait_env::EnvId, e: impl std::fmt::Display) -> gait_env::EnvError {
    gait_env::EnvError::Backend {
        id: id.clone(),
        message: e.to_string(),
    }
}

pub use activity::{Activity, wrap_deg, wrap_rad};
pub use base::{BaseModule, BaseModules};
pub use gesture::{HELLO_STROKES, HandGoal, IN_CM, OUT_CM, RAISED_CM, Waves, hand_up_out_cm};
pub use goto::{GotoConfig, GotoEnv, GotoInfo};
pub use joint_walk::{JointWalkConfig, JointWalkEnv, JointWalkInfo, joint_walk_v2};

/// How often a level checks that the robot stays up while it holds a pose (the
/// pose's settle time, the walk's goal hold), seconds: 20 ms, a whole number of
/// physics steps at any step that divides it.
pub const CHECK_EVERY_S: f64 = 0.02;

/// The longest action time, seconds: a level-2 action, a pose of a sequence or
/// a cycle, a goto option's activity tick.
pub const MAX_ACTION_TIME_S: f64 = 2.0;

/// The one rule of an action time, wherever one is given (a preset, a flag, a
/// cycle file, the Python package): from one odometry reading
/// ([`CHECK_EVERY_S`], 0.02 s) to [`MAX_ACTION_TIME_S`]; `Err` says the rule.
/// Whether it is a whole number of physics steps is the physics' own check
/// (`gait_sim::SimConfig::steps_per`).
///
/// ```
/// assert!(gait_tasks::check_action_time(0.15).is_ok());
/// assert_eq!(
///     gait_tasks::check_action_time(0.01).unwrap_err(),
///     "an action time is in [0.02, 2] s"
/// );
/// assert!(gait_tasks::check_action_time(f64::NAN).is_err());
/// assert!(gait_tasks::check_action_time(1e9).is_err());
/// ```
pub fn check_action_time(seconds: f64) -> Result<(), String> {
    if (CHECK_EVERY_S..=MAX_ACTION_TIME_S).contains(&seconds) {
        Ok(())
    } else {
        Err(format!(
            "an action time is in [{CHECK_EVERY_S}, {MAX_ACTION_TIME_S}] s"
        ))
    }
}
pub use error::TaskError;
pub use fall::{FallClassifier, FallDetection, fall_features};
pub use gait_robot::Side;
pub use library::{LibraryError, LibraryPose, PoseLibrary};
pub use pose::{ExtraJoint, PoseEnv, PoseInfo, PoseRegion, PoseTarget, PoseTaskConfig};
pub use stepping::{PoseReading, StepGoal, heading_cm};
pub use walk::{
    BOTH_FEET_LOAD, DistanceFrom, START_POSE_HOLD_S, START_POSE_RAMP_S, START_SETTLE_S, Shaping,
    StartCache, TaskState, WalkEnv, WalkInfo, WalkObservation, WalkObserver, WalkTaskConfig,
    right_hand_up_out_cm, walk_observation, walk_state_joints,
};
pub use walker::{Walker, WalkerError};
