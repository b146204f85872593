//! Level 3: `goto`, a task made of activities (the paper's third level: "tasks"
//! as sequences of activities).
//!
//! A marker is placed at a random distance and bearing from where the robot stands,
//! with a heading to face. Each action of the level-3 Q-network runs one learned
//! activity (walk forward, walk backward, turn left or right, step sideways) for
//! [`GotoConfig::option_s`] seconds: the activity's walker reads the sensors and picks
//! its poses, as it learned to, from a heading it takes for its own start. An action
//! that changes the activity first holds its start posture (StandInit for the walks,
//! turns and side steps) for [`GotoConfig::settle_s`], so
//! that the next activity begins near where it learned to begin; so does an action
//! that goes on with an activity that has run [`GotoConfig::resettle_after_s`]. The state
//! is where the marker is relative to the robot by the robot's own account (odometry
//! of the feet and the inertial unit's yaw) and how far its heading is from the one
//! to face. The episode ends when the robot believes it stands within
//! [`GotoConfig::reach_m`] of the marker, facing within
//! [`GotoConfig::heading_tolerance_deg`] (each less a margin for the estimate's
//! error, [`GotoConfig::stop_margin_m`] and [`GotoConfig::stop_margin_deg`]), on a
//! fall, or at the time limit.
//!
//! Rewards: `goal` (+10), `fall` (-10), `time` (a small cost a second), and a
//! potential-based `progress` term (Ng, Harada and Russell 1999) that pays each
//! metre and radian the robot's estimate comes closer, so that a random marker
//! 0.5-2 m away is not a needle in a haystack.

mod config;
mod env;

pub use config::GotoConfig;
pub use env::{GotoEnv, GotoInfo, Marker};

/// The size of the goto task's observation: the marker ahead and to the left by the
/// robot's estimate (metres), and the sine and cosine of the heading error.
pub const GOTO_OBSERVATION_SIZE: usize = 4;
