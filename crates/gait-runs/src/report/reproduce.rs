//! `reproduce`: the whole paper in one process (the fall module, the 12 poses, the
//! action-time sweep, the baseline, and for a preset that asks, the robustness table
//! on terrains and pushes), then the report. Each step is a library call
//! into its own subfolder and resumes what an interrupted run left there, so the same
//! call after Ctrl-C goes on where it stopped.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use gait_robot::RobotModel;
use gait_tasks::PoseLibrary;

use crate::eval::baseline::{BaselineJob, BaselineRun, MODES, run_baseline};
pub use crate::eval::robust_poses::REPRODUCE_TRIALS;
use crate::eval::robust_poses::{
    ROBUST_VERIFY_FILE, RobustCheck, RobustVerify, verify_robust_into,
};
use crate::eval::trials::TrialConfig;
use crate::gaits::cycle::CycleRow;
use crate::gaits::robustness::{RobustnessTable, robustness_of_run};
use crate::levels::ablation::{AblationJob, AblationRun, ablations_of, run_ablations};
use crate::levels::poses::{PosesJob, PosesRun, run_poses, targets};
use crate::levels::walk_run::{WalkJob, WalkRun, run_walk, walk_library};
pub use crate::report::markdown::{REPORT_FILE, TASK_RUN_DIR};
use crate::runner::error::{Result, ResultExt, RunError, io};
use crate::runner::fall::{self, FallModule, FallReport};
use crate::runner::preset::Preset;
use crate::runner::progress::Progress;
use crate::runner::rundir::write_atomic;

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
    /// Trials a pose of the randomised verify, for a preset whose poses are learned
    /// against it (`pose_learning.robust_trials`); [`REPRODUCE_TRIALS`] by default.
    pub verify_trials: usize,
    /// Set by Ctrl-C.
    pub stop: Option<&'a AtomicBool>,
}

/// What a reproduction produced, step by step.
pub struct ReproduceRun {
    /// The fall module's held-out test, and whether it was read back.
    pub fall: (FallReport, bool),
    /// Level 1.
    pub poses: PosesRun,
    /// The randomised verify of its library, for a preset that learns against it.
    pub robust: Option<RobustVerify>,
    /// Level 2.
    pub walk: WalkRun,
    /// Table 3's ablation rows (none for a course).
    pub ablations: Vec<AblationRun>,
    /// A course's walkers' cycles (none for the paper's 8 cm).
    pub cycles: Vec<CycleRow>,
    /// The baseline.
    pub baseline: BaselineRun,
    /// The robustness table (for a preset that asks for one), and whether it was
    /// read back.
    pub robustness: Option<(RobustnessTable, bool)>,
    /// The activities beyond walking forward (for a preset whose `[reproduce]` asks).
    pub activities: Vec<crate::levels::activity::ActivitySummary>,
    /// The level-3 task over them, when every activity it acts with was learned.
    pub task: Option<crate::levels::goto::TaskRunSummary>,
    /// The walk by continuous control (for a preset with a `[joint_walk]` table),
    /// and whether it was read back.
    pub joint_walk: Option<(crate::levels::joint_walk_run::JointWalkRunSummary, bool)>,
    /// The report's Markdown.
    pub report: String,
    /// Where it was written.
    pub report_file: PathBuf,
    /// The replay pages written.
    pub replays: Vec<PathBuf>,
    /// Wall time, seconds.
    pub wall_s: f64,
}

/// The most harder trials a cycle gets in a reproduction (fewer if the walkers get
/// fewer; a course's trials are long, and the gait-cycle target's 100 are `gaitlab
/// eval cycle:FILE --trials 100`).
pub const CYCLE_ROBUST_TRIALS: usize = 20;

/// What a reproduction tells as it goes: a step begins, a step's result.
pub enum Event<'a> {
    /// A step begins (its name).
    Begin(&'a str),
    /// The fall module, and whether it was read back.
    Fall(&'a FallReport, bool),
    /// Level 1 is done.
    Poses(&'a PosesRun),
    /// The randomised verify of the library is done.
    RobustVerify(&'a RobustVerify),
    /// Level 2 is done.
    Walk(&'a WalkRun),
    /// The ablation rows are done.
    Ablations(&'a [AblationRun]),
    /// The walkers' cycles are extracted and tried.
    Cycles(&'a [CycleRow]),
    /// The baseline is done.
    Baseline(&'a BaselineRun),
    /// The robustness table is done (and whether it was read back).
    Robustness(&'a RobustnessTable, bool),
    /// The activities are learned and tried.
    Activities(&'a [crate::levels::activity::ActivitySummary]),
    /// The level-3 task is learned and tried.
    Task(&'a crate::levels::goto::TaskRunSummary),
    /// The walk by continuous control is learned and tried (and whether it was read
    /// back).
    JointWalk(&'a crate::levels::joint_walk_run::JointWalkRunSummary, bool),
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
    // The levels' own tables are read before anything runs: a bad one is named now.
    let goto: crate::levels::goto::GotoConfig = preset.table()?;
    let joint_walk = preset.table_if::<crate::levels::joint_walk::JointWalkSettings>()?;
    // One reproduction a directory at a time; each step also locks its own folder.
    let _lock = crate::runner::rundir::lock_run_dir(out)?;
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

    on(Event::Begin("level 1: poses"));
    let poses = run_poses(
        PosesJob {
            robot,
            preset,
            preset_name: job.preset_name,
            targets: targets(&[], preset, robot)?,
            seed: job.seed,
            out: &out.join("poses"),
            fall_module: Some(module.clone()),
            start_poses: None,
            stop: job.stop,
        },
        progress,
    )
    .with_context(|| again("level 1"))?;
    on(Event::Poses(&poses));
    stopped()?;

    let library_path = out.join("poses").join(crate::levels::poses::LIBRARY_FILE);
    let full = PoseLibrary::load(&library_path, robot)?;
    // A preset that asks its poses to hold under randomised servos is checked so.
    let robust = if preset.pose_learning.robust_trials > 0 {
        on(Event::Begin("level 1: randomised verify"));
        let check = RobustCheck::new(job.verify_trials, job.seed);
        let file = out.join("poses").join(ROBUST_VERIFY_FILE);
        let (verify, _) = verify_robust_into(robot, preset, &full, &check, &file)
            .with_context(|| again("the randomised verify"))?;
        on(Event::RobustVerify(&verify));
        stopped()?;
        Some(verify)
    } else {
        None
    };

    on(Event::Begin("level 2: walking, action-time sweep"));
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
            fall_module: Some(module.clone()),
            robust_trials: job.robust_trials,
            stop: job.stop,
        },
        progress,
    )
    .with_context(|| again("level 2"))?;
    on(Event::Walk(&walk));
    stopped()?;

    // A course's walkers repeat: their cycles, open-loop.
    let cycles = if crate::levels::walk_run::is_course(&preset.walk) {
        on(Event::Begin("level 2: gait cycles"));
        let task = &preset.walk;
        let rows = crate::gaits::cycle::cycles_of_run(
            &out.join("walk"),
            robot,
            &preset.sim,
            &crate::levels::walk_run::paper_trials(task, job.seed),
            &crate::levels::walk_run::robust_trials(
                task,
                job.robust_trials.min(CYCLE_ROBUST_TRIALS),
                job.seed,
            ),
        )
        .with_context(|| again("the gait cycles"))?;
        crate::runner::rundir::write_json(
            &out.join("walk").join(crate::gaits::cycle::CYCLES_FILE),
            &rows,
        )?;
        on(Event::Cycles(&rows));
        stopped()?;
        rows
    } else {
        Vec::new()
    };

    let ablations = if ablations_of(&preset.walk).is_empty() {
        Vec::new()
    } else {
        on(Event::Begin("level 2: ablation rows"));
        let rows = run_ablations(
            &AblationJob {
                robot,
                preset,
                preset_name: job.preset_name,
                library: &library,
                library_path: &library_path,
                seed: job.seed,
                out,
                fall_module: &module,
                robust_trials: job.robust_trials,
                stop: job.stop,
            },
            progress,
        )
        .with_context(|| again("the ablation rows"))?;
        on(Event::Ablations(&rows));
        stopped()?;
        rows
    };

    on(Event::Begin("baseline: ZMP walking engine"));
    // The baseline's wall as `eval` places it, or the preset's beyond a course.
    let sim = gait_sim::SimConfig {
        wall_distance_m: if crate::levels::walk_run::is_course(&preset.walk) {
            preset.sim.wall_distance_m
        } else {
            crate::gaits::by_name::DEFAULT_WALL_DISTANCE_M
        },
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

    let robustness = if preset.robustness.trials > 0 {
        on(Event::Begin("robustness: terrains and pushes"));
        let (table, read_back) = robustness_of_run(out, robot, preset, job.seed, progress)
            .with_context(|| again("the robustness table"))?;
        on(Event::Robustness(&table, read_back));
        stopped()?;
        Some((table, read_back))
    } else {
        None
    };

    let (activities, task) = if preset.reproduce.activities && !preset.activity.is_empty() {
        // Level 3 learns beside the activities, once those it acts with are done.
        let names = preset.activities();
        let task_dir = out.join(TASK_RUN_DIR);
        let activities_dir = out.join(crate::levels::activity::ACTIVITIES_DIR);
        let trials = job.robust_trials.max(1);
        let after = if goto.activities.iter().all(|a| names.contains(a)) {
            on(Event::Begin(
                "level 2: activities beyond walking forward, and level 3: goto once those it acts with are learned",
            ));
            let (module, task_dir, activities_dir) = (&module, &task_dir, &activities_dir);
            let run = move |progress: &dyn Progress| {
                crate::levels::goto::run_task(
                    crate::levels::goto::TaskJob {
                        robot,
                        preset,
                        preset_name: job.preset_name,
                        activities: activities_dir,
                        seed: job.seed,
                        out: task_dir,
                        fall_module: Some(module.clone()),
                        trials,
                        stop: job.stop,
                    },
                    progress,
                )
                .map(|(summary, _)| summary)
                .with_context(|| again("level 3"))
            };
            Some(crate::levels::activity::After {
                needs: &goto.activities,
                units: goto.total_steps + trials as u64,
                run: Box::new(run),
            })
        } else {
            on(Event::Begin("level 2: activities beyond walking forward"));
            progress.note("level 3 skipped: goto.activities names an activity the preset has no [activity.NAME] for");
            None
        };
        let (done, task) = crate::levels::activity::activities_of_run(
            out,
            robot,
            preset,
            job.preset_name,
            &library,
            &library_path,
            &module,
            job.seed,
            job.robust_trials,
            job.stop,
            after,
            progress,
        )
        .with_context(|| again("the activities"))?;
        on(Event::Activities(&done));
        if let Some(summary) = &task {
            on(Event::Task(summary));
        }
        stopped()?;
        (done, task)
    } else {
        (Vec::new(), None)
    };

    let joint_walk = match joint_walk {
        Some(settings) => {
            on(Event::Begin("level 2: the walk by continuous control"));
            let done = crate::levels::joint_walk_run::reproduce_joint_walk(
                out,
                robot,
                preset,
                job.preset_name,
                &settings,
                job.seed,
                job.robust_trials.max(1),
                job.stop,
                progress,
            )
            .with_context(|| again("the walk by continuous control"))?;
            on(Event::JointWalk(&done.0, done.1));
            stopped()?;
            Some(done)
        }
        None => None,
    };

    let report = crate::report::html::write_reports(out)?;
    let report_file = out.join(REPORT_FILE);
    let mut replays: Vec<PathBuf> = crate::levels::walk_run::walker_dirs(&out.join("walk"))?
        .into_iter()
        .map(|d| d.join(crate::levels::walk_run::REPLAY_FILE))
        .collect();
    replays.extend(baseline.replays.iter().cloned());
    for a in &activities {
        replays.push(
            out.join(crate::levels::activity::ACTIVITIES_DIR)
                .join(a.activity.name())
                .join(crate::levels::walk_run::REPLAY_FILE),
        );
    }
    if task.is_some() {
        replays.push(
            out.join(TASK_RUN_DIR)
                .join(crate::levels::walk_run::REPLAY_FILE),
        );
    }
    Ok(ReproduceRun {
        fall,
        poses,
        robust,
        walk,
        ablations,
        cycles,
        baseline,
        robustness,
        activities,
        task,
        joint_walk,
        report,
        report_file,
        replays,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// The baseline's trials in a reproduction: `trials` of 5 s, the start perturbed by
/// up to 2° a joint, the preset's sensor noise; for a course, as long as the walkers'
/// trials and over the course's distance, so that the two compare.
pub fn baseline_trials(trials: usize, seed: u64, preset: &Preset) -> TrialConfig {
    let walkers = crate::levels::walk_run::paper_trials(&preset.walk, seed);
    let course = crate::levels::walk_run::is_course(&preset.walk);
    TrialConfig {
        trials,
        seconds: if course { walkers.seconds } else { 5.0 },
        goal_distance_m: if course {
            walkers.goal_distance_m
        } else {
            TrialConfig::default().goal_distance_m
        },
        stop_at_goal: course,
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
        .is_ok_and(|old| crate::runner::rundir::same_tables(&old, job.preset, &["sim", "fall"]))
        && dir.join(fall::MODULE_FILE).is_file();
    if built && let Ok(r) = crate::runner::rundir::read_summary(&dir.join(fall::REPORT_FILE)) {
        return Ok((r, true));
    }
    std::fs::create_dir_all(&dir).map_err(io("creating", &dir))?;
    let report = fall::build(&dir, job.robot, &job.preset.sim, &job.preset.fall, job.seed)?;
    write_atomic(&dir.join("config.toml"), config.as_bytes())?;
    Ok((report, false))
}
