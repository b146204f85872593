//! The subcommands: each parses its flags into a validated config, calls the library
//! (`gait-runs`) and prints what it returned.

pub mod activity;
pub mod baseline;
pub mod eval;
pub mod export;
pub mod fall;
pub mod info;
pub mod poses;
pub mod reproduce;
pub mod robustness;
pub mod stand;
pub mod task;
pub mod view;
pub mod walk;

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result, bail};
use gait_runs::prelude::RobotModel;
use gait_runs::preset::{LevelTable, Preset};

/// The options of the learning commands above level 1's (`activity learn`, `task
/// learn`), which start from the `gait` preset.
#[derive(clap::Args, Debug)]
pub struct LearnOptions {
    /// Preset (name in presets/ or a path).
    #[arg(long, default_value = "gait")]
    pub preset: String,
    /// Root seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Run directory (default runs/<what>-<preset>-seed<seed>); an existing one resumes.
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Environment steps (overrides the preset's budget of this level).
    #[arg(long)]
    pub steps: Option<u64>,
    /// A trained fall module to use instead of building one in the run directory: its
    /// `fall_module.safetensors`, or the `fall` directory of a run.
    #[arg(long)]
    pub fall_module: Option<std::path::PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

impl LearnOptions {
    /// `--out`, or the default run directory of `what` learned with the preset
    /// `preset_name` (`runs/<what>-<preset>-seed<seed>`).
    pub fn out_dir(&self, what: &str, preset_name: &str) -> std::path::PathBuf {
        self.out
            .clone()
            .unwrap_or_else(|| gait_runs::rundir::default_dir(what, preset_name, self.seed))
    }
}

/// Loads the robot description ([`gait_runs::load_robot`]), with the file in the
/// error.
pub fn load_robot(path: &Path) -> Result<RobotModel> {
    Ok(gait_runs::load_robot(path)?)
}

/// Loads a preset and applies a `--steps` override to the step budget `field` picks.
pub fn preset_with_steps(
    name: &str,
    steps: Option<u64>,
    flag: &str,
    field: impl Fn(&mut Preset) -> &mut u64,
) -> Result<(String, Preset)> {
    let (name, mut preset) = Preset::load(name)?;
    if let Some(steps) = given_steps(steps, flag)? {
        *field(&mut preset) = steps;
        // Checked with the learner it budgets, before anything is written.
        preset
            .validate_learners()
            .with_context(|| format!("{flag} {steps}"))?;
    }
    Ok((name, preset))
}

/// Loads a preset and applies a `--steps` override to the step budget `field` picks
/// in the level's own table `T` (`[goto]`), checked as the level checks its table.
pub fn preset_with_table_steps<T: LevelTable>(
    name: &str,
    steps: Option<u64>,
    flag: &str,
    field: impl Fn(&mut T) -> &mut u64,
) -> Result<(String, Preset)> {
    let (name, mut preset) = Preset::load(name)?;
    if let Some(steps) = given_steps(steps, flag)? {
        let mut table: T = preset.table()?;
        *field(&mut table) = steps;
        preset.set_table(&table);
        // Checked with the learner it budgets, before anything is written.
        preset
            .table::<T>()
            .with_context(|| format!("{flag} {steps}"))?;
    }
    Ok((name, preset))
}

/// A step budget given as `flag`, refused at 0.
fn given_steps(steps: Option<u64>, flag: &str) -> Result<Option<u64>> {
    if steps == Some(0) {
        bail!("{flag} 0: give at least one environment step");
    }
    Ok(steps)
}

/// How a run's last line opens the list of its files: "wrote", or, for a finished run
/// read back from a read-only file system (whose files were kept as they were),
/// "read back (read-only file system, nothing written):".
pub fn wrote() -> &'static str {
    if gait_runs::rundir::kept_read_only() {
        "read back (read-only file system, nothing written):"
    } else {
        "wrote"
    }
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

/// The clause a summary line adds for results read back from an earlier invocation
/// ("" when there are none).
pub fn read_back_note(read_back: usize) -> String {
    if read_back > 0 {
        format!("; {read_back} read back from an earlier invocation")
    } else {
        String::new()
    }
}
