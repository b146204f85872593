//! A walk by continuous control of the legs' joint targets, the field's method beside
//! the paper's: B-Human's learned NAO walk (20 ms control, leg targets as offsets
//! from a bent-knee posture, a phase clock at 1.5 Hz) and MuJoCo Playground's OP3
//! joystick task (target = default pose + scale x action; velocity tracking, posture
//! and smoothness terms; randomised physics). See `docs/levels.md`, "The walk by
//! continuous control".
//!
//! - [`JointWalkConfig`]: time, posture, command, reward weights, randomisation;
//! - [`LegLayout`]: the leg joints by role from the robot's file, one action per
//!   motorised joint (the NAO's RHipYawPitch follows LHipYawPitch and has none);
//! - [`observation`]: what the robot senses, the last action, the phase clock and
//!   the command (table in the module);
//! - [`reward`]: the named terms (table in the module);
//! - [`JointWalkEnv`]: the environment, terminated by a fall (ground truth), and
//!   [`joint_walk_v2`], the environment inside its time limit.
//!
//! ## Versions
//! - v2: the inertial unit's heading since the start observed (one value more,
//!   last), a `heading` term (-(yaw - yaw_start)^2). Under v1 a walker learned with
//!   the teacher drifted 21-99 degrees off its heading in 30 s trials.
//! - v1: the `progress` term (speed along the start heading as a share of the
//!   command, from the first shuffle on), the `velocity` kernel's weight 0.5 and
//!   `fall` 10, and the walk's own wall 30 m ahead (`wall_distance_m`). Under v0
//!   a check read 0.42 m in 20 s after 300 000 steps: the world's wall, 0.5 m
//!   ahead, stopped it, so that v0 measured no reward.
//! - v0: the first version.
//!
//! ## Limitations
//! - One command, forward speed; no sideways or turning command yet.
//! - The feet's rise for `clearance` is measured from their start height, so it
//!   means foot clearance only on level ground.
//! - The `work` term is a difference of the world's running work counter: its last
//!   bits depend on how much work the world did before the episode, so two runs of
//!   one seed may differ in the last bit of that term (about one step in 10^6).

pub mod command;
mod config;
mod env;
mod episode;
mod legs;
pub mod observation;
mod reference;
pub mod reward;

pub use command::{Command, CommandSampling, HEADING_LEASH_RAD, STILL_M_S, STILL_RAD_S, leash_rad};
pub use config::{
    JointWalkConfig, JointWalkRandomisation, JointWalkRewards, ObservationNoise, PUSH_DURATION_S,
};
pub use env::{JOINT_WALK_NAME, JOINT_WALK_VERSION, JointWalkEnv, JointWalkInfo};
pub use episode::EpisodeDraws;
pub use legs::LegLayout;
pub use reference::{Feedforward, ReferenceCycle, ReferenceGrid};

use gait_env::TimeLimit;
use gait_robot::RobotModel;
use gait_sim::SimConfig;

use crate::TaskError;

/// `NaoJointWalk-v2`: [`JointWalkEnv`] of `robot` in a world built with `sim`,
/// truncated after `config.episode_s` ([`JointWalkConfig::max_episode_steps`]).
pub fn joint_walk_v2(
    robot: &RobotModel,
    sim: SimConfig,
    config: JointWalkConfig,
) -> Result<TimeLimit<JointWalkEnv>, TaskError> {
    let max_steps = config.max_episode_steps();
    let env = JointWalkEnv::new(robot, sim, config)?;
    Ok(TimeLimit::new(env, max_steps))
}
