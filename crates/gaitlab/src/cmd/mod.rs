//! The subcommands: each parses its flags into a validated config and calls the library.

pub mod baseline;
pub mod eval;
pub mod fall;
pub mod poses;
pub mod reproduce;
pub mod stand;
pub mod walk;

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result};
use gait_robot::RobotModel;

/// Loads the robot description, with the file in the error.
pub fn load_robot(path: &Path) -> Result<RobotModel> {
    RobotModel::load(path).with_context(|| format!("loading robot {}", path.display()))
}

/// A flag that Ctrl-C sets; long runs checkpoint and stop when they see it.
pub fn stop_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    // A second handler cannot be installed (tests call this more than once): ignore that.
    let _ = ctrlc::set_handler(move || {
        eprintln!(
            "\ngaitlab: interrupted; writing checkpoints (run the same command again to resume)"
        );
        f.store(true, Ordering::SeqCst);
    });
    flag
}
