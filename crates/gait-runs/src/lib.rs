//! # gait-runs: gaitlab's runs as a library
//!
//! Everything a `gaitlab` command does, as functions that return typed results; the
//! binary only parses flags, draws progress and prints.
//!
//! * [`level`]: the level runner. A [`level::Level`] (its environments, what a
//!   success is, its typed result) and a [`gait_learn::Learner`] meet in
//!   [`level::run_level`], which trains, checks greedily, keeps the first or the best
//!   success, restarts a learner that found nothing, checkpoints and resumes.
//! * The levels: [`poses`] (level 1, the 12 poses) and [`walk`] (level 2, walking;
//!   [`walk_run`] the `walk learn` run over it).
//! * [`fall`]: the fall module (samples, the MLP, its test) and the runs' choice of
//!   fall detection.
//! * [`eval`]: the evaluation harness (the [`eval::Gait`] trait, trials, summaries);
//!   [`gaits`] the gaits by name; [`baseline`] the ZMP engine as a gait and Table 4.
//! * [`preset`], [`rundir`]: presets read and validated once; run directories that
//!   resume only their own configuration.
//! * [`reproduce`]: the whole paper in one process; [`report`] its Markdown report
//!   from the typed summaries, with the paper's numbers from [`paper`];
//!   [`schedule`] runs its activities and its task side by side, each once what it
//!   needs is done.
//! * [`cycle`]: a learned walker's repeating cycle, and the cycle as a gait.
//! * [`robust_poses`]: whether the poses of a library hold under a step command,
//!   randomised servos and sensor noise.
//! * [`replay`], [`curves`], [`picture`]: 3D replay pages, learning curves, pose
//!   pictures. [`progress`]: how long work reports its progress.
//! * [`error`]: the one error type, [`RunError`], with the offending values in its
//!   fields.

pub mod ablation;
pub mod activity;
pub mod baseline;
pub mod command_goto;
pub mod command_walker;
pub mod curves;
pub mod cycle;
pub mod data;
pub mod error;
pub mod eval;
pub mod fall;
pub mod gaits;
pub mod goto;
pub mod joint_walk;
pub mod joint_walk_run;
pub mod joint_walker;
pub mod joint_walker_export;
pub mod level;
pub mod paper;
pub mod picture;
pub mod poses;
pub mod preset;
pub mod progress;
pub mod replay;
pub mod report;
pub mod report_html;
pub mod reproduce;
pub mod robust_poses;
pub mod robustness;
pub mod rundir;
pub mod schedule;
pub mod teacher;
pub mod walk;
pub mod walk_run;

pub use error::{Result, ResultExt, RunError};
