//! `reproduce`: the whole paper in one process (the fall module, the 12 poses, the
//! action-time sweep, the baseline), then the report. Each step is a library call
//! into its own subfolder and resumes what an interrupted run left there, so the same
//! call after Ctrl-C goes on where it stopped.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use gait_robot::RobotModel;
use gait_tasks::PoseLibrary;

use crate::baseline::{BaselineJob, BaselineRun, MODES, run_baseline};
use crate::error::{Result, ResultExt, RunError, io};
use crate::eval::TrialConfig;
use crate::fall::{self, FallModule, FallReport};
use crate::poses::{PosesJob, PosesRun, run_poses, targets};
use crate::preset::Preset;
use crate::progress::Progress;
use crate::rundir::write_atomic;
use crate::walk_run::{WalkJob, WalkRun, run_walk, walk_library};

/// A reproduction.
pub struct ReproduceJob<'a> {
    /// The robot.
    pub robot: &'a RobotModel,
    /// The preset, read once.
    pub preset: &'a Preset,
    /// Its name.
    pub preset_name: &'a str,
    /// Root seed.
    pub seed: u64,
    /// The run directory.
    pub out: &'a Path,
    /// Trials of the walkers' harder test.
    pub robust_trials: usize,
    /// Trials of the baseline per mode.
    pub baseline_trials: usize,
    /// Set by Ctrl-C.
    pub stop: Option<&'a AtomicBool>,
}

/// What a reproduction produced, step by step.
pub struct ReproduceRun {
    /// The fall module's held-out test, and whether it was read back.
    pub fall: (FallReport, bool),
    /// Level 1.
    pub poses: PosesRun,
    /// Level 2.
    pub walk: WalkRun,
    /// The baseline.
    pub baseline: BaselineRun,
    /// The report's Markdown.
    pub report: String,
    /// Where it was written.
    pub report_file: PathBuf,
    /// The replay pages written.
    pub replays: Vec<PathBuf>,
    /// Wall time, seconds.
    pub wall_s: f64,
}

/// The report file of a reproduction.
pub const REPORT_FILE: &str = "report.md";

/// What a reproduction tells as it goes: a step begins, a step's result.
pub enum Event<'a> {
    /// A step begins (its name).
    Begin(&'a str),
    /// The fall module, and whether it was read back.
    Fall(&'a FallReport, bool),
    /// Level 1 is done.
    Poses(&'a PosesRun),
    /// Level 2 is done.
    Walk(&'a WalkRun),
    /// The baseline is done.
    Baseline(&'a BaselineRun),
}

/// Runs every step of the paper into `job.out`, then writes the report. `on` hears
/// each step begin and end ([`Event`]).
pub fn reproduce(
    job: &ReproduceJob<'_>,
    progress: &dyn Progress,
    on: &mut dyn FnMut(Event<'_>),
) -> Result<ReproduceRun> {
    let start = Instant::now();
    let (robot, preset, out) = (job.robot, job.preset, job.out);
    std::fs::create_dir_all(out).map_err(io("creating", out))?;
    let stopped = || -> Result<()> {
        if job
            .stop
            .is_some_and(|s| s.load(std::sync::atomic::Ordering::SeqCst))
        {
            return Err(RunError::InterruptedBetweenSteps);
        }
        Ok(())
    };
    let again = |what: &str| format!("{what} failed; run `gaitlab reproduce` again to resume");
    on(Event::Begin("fall module"));
    let fall = fall_module(job).with_context(|| again("the fall module"))?;
    on(Event::Fall(&fall.0, fall.1));
    stopped()?;
    let module_file = out.join("fall").join(fall::MODULE_FILE);
    let module = FallModule::load(&module_file, robot)?;

    on(Event::Begin("level 1: 12 poses"));
    let poses = run_poses(
        PosesJob {
            robot,
            preset,
            preset_name: job.preset_name,
            targets: targets(&[])?,
            seed: job.seed,
            out: &out.join("poses"),
            fall_module: Some(module.clone()),
            stop: job.stop,
        },
        progress,
    )
    .with_context(|| again("level 1"))?;
    on(Event::Poses(&poses));
    stopped()?;

    on(Event::Begin("level 2: walking, action-time sweep"));
    let library_path = out.join("poses").join(crate::poses::LIBRARY_FILE);
    let full = PoseLibrary::load(&library_path, robot)?;
    let (library, unfound) = walk_library(full, preset, &library_path)?;
    if !unfound.is_empty() {
        progress.note(&format!(
            "level 2 acts on the {} poses level 1 found; not found, left out: {unfound:?}",
            library.pose.len()
        ));
    }
    let walk = run_walk(
        WalkJob {
            robot,
            preset,
            preset_name: job.preset_name,
            library: &library,
            library_path: &library_path,
            action_times_s: &preset.walk_learning.action_times_s,
            seed: job.seed,
            out: &out.join("walk"),
            fall_module: Some(module),
            robust_trials: job.robust_trials,
            stop: job.stop,
        },
        progress,
    )
    .with_context(|| again("level 2"))?;
    on(Event::Walk(&walk));
    stopped()?;

    on(Event::Begin("baseline: ZMP walking engine"));
    let sim = gait_sim::SimConfig {
        wall_distance_m: crate::gaits::DEFAULT_WALL_DISTANCE_M,
        ..preset.sim.clone()
    };
    let baseline = run_baseline(
        &BaselineJob {
            robot,
            preset_name: job.preset_name,
            sim: &sim,
            trials: baseline_trials(job.baseline_trials, job.seed, preset),
            modes: MODES.iter().map(|m| m.to_string()).collect(),
            out: &out.join("baseline"),
        },
        progress,
    )
    .with_context(|| again("the baseline"))?;
    on(Event::Baseline(&baseline));
    stopped()?;

    let report = crate::report::render(out)?;
    let report_file = out.join(REPORT_FILE);
    write_atomic(&report_file, report.as_bytes())?;
    let mut replays: Vec<PathBuf> = crate::walk_run::walker_dirs(&out.join("walk"))?
        .into_iter()
        .map(|d| d.join(crate::walk_run::REPLAY_FILE))
        .collect();
    replays.extend(baseline.replays.iter().cloned());
    Ok(ReproduceRun {
        fall,
        poses,
        walk,
        baseline,
        report,
        report_file,
        replays,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// The baseline's trials in a reproduction: `trials` of 5 s, the start perturbed by
/// up to 2° a joint, the preset's sensor noise.
pub fn baseline_trials(trials: usize, seed: u64, preset: &Preset) -> TrialConfig {
    TrialConfig {
        trials,
        seconds: 5.0,
        seed,
        start_perturbation_deg: 2.0,
        noise: preset.sim.noise,
        ..TrialConfig::default()
    }
}

/// Builds the fall module into `out/fall`, or reads it back when the folder holds
/// one built from the same preset.
fn fall_module(job: &ReproduceJob<'_>) -> Result<(FallReport, bool)> {
    let dir = job.out.join("fall");
    let config = job.preset.to_toml();
    // Built from the same [sim] and [fall] tables: what the module depends on.
    let built = std::fs::read_to_string(dir.join("config.toml"))
        .is_ok_and(|old| crate::rundir::same_tables(&old, job.preset, &["sim", "fall"]))
        && dir.join(fall::MODULE_FILE).is_file();
    if built && let Ok(r) = crate::report::read_summary(&dir.join(fall::REPORT_FILE)) {
        return Ok((r, true));
    }
    std::fs::create_dir_all(&dir).map_err(io("creating", &dir))?;
    let report = fall::build(&dir, job.robot, &job.preset.sim, &job.preset.fall, job.seed)?;
    write_atomic(&dir.join("config.toml"), config.as_bytes())?;
    Ok((report, false))
}
