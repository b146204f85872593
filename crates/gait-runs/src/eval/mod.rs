//! Evaluation, over the runner: the trials harness ([`trials`], re-exported here: the
//! [`Gait`] trait, trials, summaries), the replays' frames ([`replay`]), the ZMP
//! engine as a gait and Table 4 ([`baseline`]), a list of poses held in turn
//! ([`pose_sequence`]), the paper's numbers ([`paper`]) and
//! whether a library's poses hold under a step command, randomised servos and noise
//! ([`robust_poses`]). It imports the runner only.

pub mod baseline;
pub mod paper;
pub mod pose_sequence;
pub mod replay;
pub mod robust_poses;
pub mod trials;

pub use trials::*;
