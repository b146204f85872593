//! # gait-runs: gaitlab's runs as a library
//!
//! Everything a `gaitlab` command does, as functions that return typed results; the
//! binary only parses flags, draws progress and prints, and depends on this crate
//! alone ([`prelude`] re-exports the words of the crates under it that it speaks).
//!
//! Five layers, lowest first, one directory each; a file imports from its own layer
//! or a lower one and never from a higher one, and no circle of imports takes more
//! than two files (`tests/layers.rs` reads the tree and checks it):
//!
//! * [`runner`]: the level runner ([`level::run_level`] over a [`level::Level`] and a
//!   [`gait_learn::Learner`]: trains, checks greedily, keeps the first or the best
//!   success, restarts a learner that found nothing, checkpoints and resumes), the
//!   gait contract a finished level hands over ([`runner::gait::Gait`]), run
//!   directories ([`rundir`]) and a level run's one prologue
//!   ([`runner::prologue::RunStart`]), the presets' core ([`preset`]; a table a level
//!   owns is read by the level, [`preset::LevelTable`]), the data folder and the one
//!   robot loader ([`load_robot`]), the fall module ([`fall`]), learning curves and
//!   pose pictures, progress and the one error type, [`RunError`].
//! * [`eval`]: trials of any gait measured the same way, replays' frames, the ZMP
//!   engine as a gait and Table 4 ([`baseline`]), the paper's numbers ([`paper`]),
//!   whether a library's poses hold under randomised servos and noise
//!   ([`robust_poses`]).
//! * [`levels`]: level 1, the poses ([`poses`]); level 2, walking ([`walk`], its run
//!   [`walk_run`]) and the other activities ([`activity`]); level 3, the task
//!   ([`goto`]); Table 3's ablation rows; the walk by continuous control
//!   ([`joint_walk`]) and the command walker.
//! * [`gaits`]: every gait by name, a learned walker's repeating cycle ([`cycle`]),
//!   the robustness table ([`robustness`]).
//! * [`report`]: the Markdown report from the typed summaries, its HTML pages
//!   ([`report_html`]), and [`reproduce`], the whole paper in one process.
//!
//! The modules' old paths (`gait_runs::walk`, `gait_runs::eval::Gait`, ...) are
//! re-exported here for other crates; inside the crate a file names the file it
//! imports (`crate::levels::walk::WalkLevel`).

pub mod eval;
pub mod gaits;
pub mod levels;
pub mod report;
pub mod runner;

// The paths other crates have always used; inside the crate a file names the file it
// imports by its layer (`crate::levels::walk::WalkLevel`).
pub use eval::{baseline, paper, replay, robust_poses};
pub use gaits::{cycle, robustness};
pub use levels::{
    ablation, activity, command_goto, command_walker, goto, joint_walk, joint_walk_run,
    joint_walker, joint_walker_export, poses, schedule, teacher, walk, walk_run,
};
pub use report::{html as report_html, reproduce};
pub use runner::{curves, data, error, fall, level, picture, preset, progress, rundir};

pub use error::{Result, ResultExt, RunError};
pub use runner::data::load_robot;

/// The words of the crates under this one that a caller of the runs speaks (the
/// robot, the physics, the levels' tasks, the networks), re-exported so that the
/// binary and the Python extension depend on this crate alone.
pub mod prelude {
    pub use gait_env::{
        BoxSpace, Discrete, Env, EnvError, Step, TimeLimit, TimeLimitInfo, check_env,
    };
    pub use gait_learn::nn::{Kernel, Mlp, Network, Tape, load_mlp, save_onnx};
    pub use gait_learn::{BoxPolicy, derive_seed_indexed};
    pub use gait_robot::{JointId, Joints, RobotModel};
    pub use gait_sim::{Ground, SensorNoise, Sensors, SimConfig, Terrain, World, mujoco_version};
    pub use gait_tasks::activity::Measure;
    pub use gait_tasks::joint_walk::JointWalkRandomisation;
    pub use gait_tasks::{
        Activity, DistanceFrom, FallDetection, HELLO_STROKES, JointWalkEnv, JointWalkInfo,
        LibraryPose, PoseEnv, PoseInfo, PoseLibrary, PoseRegion, PoseTarget, Side, WalkEnv,
        WalkInfo, check_action_time, joint_walk_v2,
    };
    pub use gait_walk::WalkSettings;
}
