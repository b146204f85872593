//! `walk learn` as a library call: one walker per action time in parallel, their
//! trials, the typed summary (Table 3) and the learning curves.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use gait_learn::derive_seed_indexed;
use gait_robot::RobotModel;
use gait_tasks::{DistanceFrom, PoseLibrary, WalkTaskConfig};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::eval::trials::{EvalReport, TrialConfig, evaluate_recorded};
use crate::levels::walk::{
    WALKER_FILE, WalkLevel, WalkerFile, WalkerGait, WalkerResult, walker_dir,
};
use crate::runner::error::{Result, ResultExt, RunError, io};
use crate::runner::fall::FallChoice;
use crate::runner::fall::FallModule;
use crate::runner::level::LevelRun;
use crate::runner::level::{LevelPlan, PhysicsSteps, run_level, tally};
use crate::runner::preset::Preset;
use crate::runner::progress::Progress;
use crate::runner::prologue::RunStart;
use crate::runner::rundir::{WALK_TABLES, absolute, write_atomic, write_json};

/// A `walk learn` run.
pub struct WalkJob<'a> {
    /// The robot.
    pub robot: &'a RobotModel,
    /// The settings.
    pub preset: &'a Preset,
    /// The preset's name.
    pub preset_name: &'a str,
    /// The poses level 2 acts with (see [`walk_library`]).
    pub library: &'a PoseLibrary,
    /// Where the library was read from (recorded in the run's configuration).
    pub library_path: &'a Path,
    /// The action times, seconds.
    pub action_times_s: &'a [f64],
    /// Root seed.
    pub seed: u64,
    /// The run directory.
    pub out: &'a Path,
    /// A trained fall module given by the user, in place of building one.
    pub fall_module: Option<FallModule>,
    /// Trials of the harder test.
    pub robust_trials: usize,
    /// Set by Ctrl-C.
    pub stop: Option<&'a AtomicBool>,
}

/// The trials of one walker: the paper's, the harder test's.
#[derive(Debug, Clone)]
pub struct WalkerEvals {
    /// The paper's 10 trials of 5 s ([`paper_trials`]).
    pub paper: EvalReport,
    /// The harder test ([`robust_trials`]).
    pub robust: EvalReport,
}

/// One row of Table 3 as `summary.json` holds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WalkerRow {
    /// Action time, seconds.
    pub action_time_s: f64,
    /// Whether a greedy episode covered the goal distance.
    pub reached: bool,
    /// The fastest such episode's pose ids.
    pub poses_used: Vec<u8>,
    /// Its time to the goal by the sonars, seconds.
    pub time_to_goal_s: Option<f64>,
    /// The goal distance over that time, cm/s.
    pub speed_cm_s: Option<f64>,
    /// The ground-truth distance the body had moved by then, metres.
    pub truth_distance_m: Option<f64>,
    /// Environment steps until the first greedy success.
    pub iterations_to_converge: Option<u64>,
    /// Falls in the paper's trials.
    pub falls: usize,
    /// Yaw deviations in the paper's trials.
    pub deviations: usize,
    /// Number of the paper's trials.
    pub trials: usize,
    /// The paper's trials that covered the goal distance (ground truth).
    pub trials_reached: usize,
    /// Their mean distance, metres.
    pub trial_distance_m: f64,
    /// Their mean speed, cm/s.
    pub trial_speed_cm_s: f64,
    /// Number of the harder trials.
    pub robust_trials: usize,
    /// Falls in them.
    pub robust_falls: usize,
    /// Yaw deviations in them.
    pub robust_deviations: usize,
    /// Those that covered the goal distance.
    pub robust_reached: usize,
    /// The kept greedy episode's distance by the robot's own account, metres.
    #[serde(default)]
    pub kept_distance_m: Option<f64>,
    /// The speed over the goal distance in the paper's trials that covered it (ground
    /// truth), cm/s.
    #[serde(default)]
    pub trial_goal_speed_cm_s: Option<f64>,
    /// The largest yaw of the paper's trials, degrees.
    #[serde(default)]
    pub trial_max_yaw_deg: f64,
    /// The cost of transport over the paper's trials.
    #[serde(default)]
    pub trial_cost_of_transport: Option<f64>,
    /// The harder trials' mean distance (ground truth), metres.
    #[serde(default)]
    pub robust_distance_m: f64,
}

/// What `walk learn` writes to `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WalkSummary {
    /// The preset's name.
    pub preset: String,
    /// Root seed.
    pub seed: u64,
    /// The pose library's path.
    pub poses: String,
    /// Wall time of training, seconds.
    pub train_wall_seconds: f64,
    /// Walkers read back from an earlier invocation.
    #[serde(default)]
    pub walkers_read_back: usize,
    /// Each walker run's own wall time over every invocation that worked on it,
    /// summed, seconds.
    pub walker_run_seconds: f64,
    /// Wall time of this invocation, trials included, seconds.
    pub wall_seconds: f64,
    /// Environment steps over all walkers.
    pub env_steps: u64,
    /// Physics steps of training (greedy checks included) over all walkers, each over
    /// every invocation that worked on it (a resumed run counts what the interrupted
    /// one simulated); 0 in runs written before it was counted.
    #[serde(default)]
    pub physics_steps: u64,
    /// The walker runs' physics steps, by what for, likewise.
    #[serde(default)]
    pub physics: PhysicsSteps,
    /// What the sonars' distance was measured from (absent before it was recorded).
    #[serde(default)]
    pub distance_from: Option<DistanceFrom>,
    /// The goal distance of the task, metres (absent before it was recorded: 0.08).
    #[serde(default = "paper_goal_m")]
    pub goal_distance_m: f64,
    /// One row per walker.
    pub walkers: Vec<WalkerRow>,
}

fn paper_goal_m() -> f64 {
    0.08
}

/// What a `walk learn` run produced.
pub struct WalkRun {
    /// Its summary (also in `summary.json`).
    pub summary: WalkSummary,
    /// Each walker's result.
    pub results: Vec<WalkerResult>,
    /// Each walker's trials.
    pub evals: Vec<WalkerEvals>,
}

/// The page of each walker's trial 0 of the paper's trials.
pub const REPLAY_FILE: &str = "replay.html";

/// The poses level 2 acts on: the library's found poses unless the preset offers
/// the others too (`walk_learning.use_unfound_poses`); also the ids left out.
pub fn walk_library(
    mut library: PoseLibrary,
    preset: &Preset,
    path: &Path,
) -> Result<(PoseLibrary, Vec<u8>)> {
    if preset.walk_learning.use_unfound_poses {
        return Ok((library, Vec::new()));
    }
    let unfound: Vec<u8> = library
        .pose
        .iter()
        .filter(|p| !p.found)
        .map(|p| p.id)
        .collect();
    library.pose.retain(|p| p.found);
    if library.pose.is_empty() {
        return Err(RunError::NoFoundPoses {
            library: path.to_owned(),
        });
    }
    Ok((library, unfound))
}

pub use crate::runner::prologue::{RUN_POSES_FILE, claim_with_poses};

/// The seed of the walker at `action_time_s` in a run of `preset` from the root seed
/// `root`: a walker is seeded by what it is, not by its place among the action times
/// a command names, so that `walk learn --action-time 0.25` alone learns the 0.25 s
/// walker of the preset's sweep (a row of Table 3 reruns alone). An action time of the
/// preset's `walk_learning.action_times_s` (Table 3's rows) draws the stream labelled
/// `walker` at its place in that list, the seed it has always had in the sweep: the
/// `paper` preset's results are pinned, and a seed of the time alone would move them.
/// An action time the preset does not list draws the stream labelled `walker-us` at
/// the time in microseconds.
pub fn walker_seed(preset: &Preset, root: u64, action_time_s: f64) -> u64 {
    let listed = &preset.walk_learning.action_times_s;
    match listed
        .iter()
        .position(|&t| (t - action_time_s).abs() < 1e-9)
    {
        Some(row) => derive_seed_indexed(root, "walker", row as u64),
        None => derive_seed_indexed(root, "walker-us", (action_time_s * 1e6).round() as u64),
    }
}

/// Checks the action times of a run against the physics step; the error names
/// `name` (the flag or preset field they came from) and the value.
pub fn check_action_times(preset: &Preset, times: &[f64], name: &'static str) -> Result<()> {
    for &t in times {
        preset
            .sim
            .steps_per(t, name)
            .with_context(|| format!("{name} {t}"))?;
        if let Err(rule) = gait_tasks::check_action_time(t) {
            return Err(RunError::argument(name, t, rule));
        }
    }
    Ok(())
}

/// The paper's stability trials of a walker of `task`: 10 of 5 s from the exact
/// standing state, over the paper's 8 cm; for a course (a task whose distance is
/// odometry's) 10 of the course's time limit over its distance, each ending at the
/// course's end.
pub fn paper_trials(task: &WalkTaskConfig, seed: u64) -> TrialConfig {
    let (seconds, goal_distance_m) = trial_length(task);
    TrialConfig {
        trials: 10,
        seconds,
        goal_distance_m,
        stop_at_goal: is_course(task),
        seed,
        ..activity_trials(task)
    }
}

/// Whether `task` is a course (its distance by odometry): its trials end at its end.
pub fn is_course(task: &WalkTaskConfig) -> bool {
    task.distance_from == DistanceFrom::Odometry
}

/// How long a walker's trials run and the distance they time, seconds and metres: 5 s
/// and the paper's 8 cm, or a course's time limit (30 s if it has none) and distance.
fn trial_length(task: &WalkTaskConfig) -> (f64, f64) {
    match task.distance_from {
        DistanceFrom::Odometry => (task.max_episode_s.unwrap_or(30.0), task.goal_distance_m),
        DistanceFrom::Chest | DistanceFrom::Feet => (5.0, TrialConfig::default().goal_distance_m),
    }
}

pub use crate::eval::trials::ROBUST_NOISE;

/// `--robust-trials`, the size of a run's harder test: at most 10000.
pub fn check_robust_trials(trials: usize) -> Result<()> {
    if trials > 10_000 {
        return Err(RunError::argument(
            "--robust-trials",
            trials,
            "at most 10000",
        ));
    }
    Ok(())
}

/// The harder test of a walker of `task`: `trials` as long as [`paper_trials`], the
/// start perturbed by up to 2° a joint, with [`ROBUST_NOISE`].
pub fn robust_trials(task: &WalkTaskConfig, trials: usize, seed: u64) -> TrialConfig {
    let (seconds, goal_distance_m) = trial_length(task);
    TrialConfig {
        trials: trials.max(1),
        seconds,
        goal_distance_m,
        stop_at_goal: is_course(task),
        seed: derive_seed_indexed(seed, "robust", 0),
        start_perturbation_deg: 2.0,
        noise: ROBUST_NOISE,
        ..activity_trials(task)
    }
}

/// Trials that measure `task`'s activity: its direction, or its turn and drift limit
/// (the distance is set by the caller).
fn activity_trials(task: &WalkTaskConfig) -> TrialConfig {
    crate::eval::trials::ActivityGoal::of(task).apply(TrialConfig::default(), true)
}

/// Runs `walk learn`: claims the directory, trains one walker per action time in
/// parallel (reading back those already finished), runs their trials (recording trial
/// 0 of the paper's as a replay page), and writes the summary and learning curves.
pub fn run_walk(job: WalkJob<'_>, progress: &dyn Progress) -> Result<WalkRun> {
    let (robot, preset, out, times) = (job.robot, job.preset, job.out, job.action_times_s);
    check_action_times(preset, times, "action time")?;
    check_robust_trials(job.robust_trials)?;
    // Every setting is checked before anything is written (a budget a flag set
    // included); each walker has a folder of its own.
    preset.validate_learners()?;
    for (k, &t) in times.iter().enumerate() {
        if times[..k].contains(&t) {
            return Err(RunError::argument(
                "action time",
                t,
                "is given twice: each action time trains one walker in one folder",
            ));
        }
        WalkTaskConfig {
            action_time_s: t,
            ..preset.walk.clone()
        }
        .validate(&preset.sim)
        .with_context(|| format!("action time {t} s"))?;
    }
    let (_lock, fall) = RunStart {
        out,
        kind: "walk",
        robot,
        preset,
        preset_name: job.preset_name,
        seed: job.seed,
        extra: &[format!("action_times_s = {times:?}")],
        tables: WALK_TABLES,
        poses: Some((job.library, job.library_path)),
    }
    .claim_with_fall(job.fall_module.clone(), progress)?;
    progress.stage(
        "walk",
        preset.walk_dqn.total_steps * times.len() as u64,
        "steps",
    );
    let start = std::time::Instant::now();
    let runs: Vec<Result<LevelRun<_>>> = times
        .par_iter()
        .map(|&t| {
            let seed = walker_seed(preset, job.seed, t);
            let dir = walker_dir(out, t);
            learn_walker(&job, &fall, t, seed, &dir, job.stop, progress)
                .with_context(|| format!("action time {t} s"))
        })
        .collect();
    progress.finish();
    let runs: Vec<LevelRun<_>> = runs.into_iter().collect::<Result<_>>()?;
    let (read_back, physics) = tally(&runs, |w| w.result.physics);
    let results: Vec<WalkerResult> = runs.into_iter().map(|r| r.into_result().result).collect();
    let train_wall = start.elapsed().as_secs_f64();
    // Each run's own count, over its whole run: a resumed one adds to what was spent.
    let physics_steps = physics.total();

    progress.stage(
        "trials",
        (times.len() * (10 + job.robust_trials)) as u64,
        "trials",
    );
    let evals: Vec<Result<WalkerEvals>> = times
        .par_iter()
        .map(|&t| walker_trials(&job, &walker_dir(out, t), progress))
        .collect();
    progress.finish();
    let evals: Vec<WalkerEvals> = evals.into_iter().collect::<Result<_>>()?;

    let goal = preset.walk.goal_distance_m;
    let walkers = results
        .iter()
        .zip(&evals)
        .map(|(r, e)| table_3_row(r, e, goal))
        .collect();
    let summary = WalkSummary {
        preset: job.preset_name.to_owned(),
        seed: job.seed,
        poses: absolute(job.library_path).display().to_string(),
        train_wall_seconds: train_wall,
        walkers_read_back: read_back,
        walker_run_seconds: results.iter().map(|r| r.wall_s).sum(),
        wall_seconds: start.elapsed().as_secs_f64(),
        env_steps: results.iter().map(|r| r.steps).sum(),
        physics_steps,
        physics,
        distance_from: Some(preset.walk.distance_from),
        goal_distance_m: goal,
        walkers,
    };
    write_json(&out.join(crate::runner::rundir::SUMMARY_FILE), &summary)?;
    let curves = times
        .iter()
        .map(|&t| {
            let metrics = walker_dir(out, t).join("metrics.jsonl");
            crate::runner::curves::success_curve(&[(metrics, 0)], &format!("{t:.2} s"))
        })
        .collect::<Result<Vec<_>>>()?;
    crate::runner::curves::write_svg(
        &out.join(crate::runner::curves::FILE),
        &format!(
            "Level 2: training episodes that covered the {:.0} cm, by action time",
            100.0 * goal
        ),
        &curves,
    )?;
    Ok(WalkRun {
        summary,
        results,
        evals,
    })
}

/// The paper's trials and the harder test of the walker in `dir`; writes
/// `trials.json`, `trials_robust.json` and the replay of the paper's trial 0.
fn walker_trials(job: &WalkJob<'_>, dir: &Path, progress: &dyn Progress) -> Result<WalkerEvals> {
    let mut gait = WalkerGait::load(dir, job.robot)?;
    let sim = &job.preset.sim;
    let task = &job.preset.walk;
    let (paper, replay) = evaluate_recorded(
        &mut gait,
        job.robot,
        sim,
        &paper_trials(task, job.seed),
        &mut |_| progress.inc(1),
    )?;
    let robust = crate::eval::trials::evaluate(
        &mut gait,
        job.robot,
        sim,
        &robust_trials(task, job.robust_trials, job.seed),
        &mut |_| progress.inc(1),
    )?;
    write_json(&dir.join("trials.json"), &paper)?;
    write_json(&dir.join("trials_robust.json"), &robust)?;
    write_atomic(&dir.join(REPLAY_FILE), replay.to_html().as_bytes())?;
    Ok(WalkerEvals { paper, robust })
}

/// Table 3's row of a walker.
fn table_3_row(r: &WalkerResult, e: &WalkerEvals, goal: f64) -> WalkerRow {
    let (p, h) = (&e.paper.summary, &e.robust.summary);
    WalkerRow {
        action_time_s: r.action_time_s,
        reached: r.reached,
        poses_used: r.poses_used.clone(),
        time_to_goal_s: r.time_to_goal_s,
        speed_cm_s: r.speed_cm_s(goal),
        truth_distance_m: r.truth_distance_m,
        iterations_to_converge: r.iterations_to_converge,
        falls: p.falls,
        deviations: p.deviations,
        trials: p.trials,
        trials_reached: p.reached_goal,
        trial_distance_m: p.mean_distance_m,
        trial_speed_cm_s: p.mean_speed_cm_s,
        robust_trials: h.trials,
        robust_falls: h.falls,
        robust_deviations: h.deviations,
        robust_reached: h.reached_goal,
        kept_distance_m: r.kept_distance_m,
        trial_goal_speed_cm_s: p.goal_speed_cm_s,
        trial_max_yaw_deg: p.max_yaw_deg,
        trial_cost_of_transport: p.cost_of_transport,
        robust_distance_m: h.mean_distance_m,
    }
}

/// Learns one walker in `dir` (resuming whatever is there), keeping the greedy
/// policy with the fastest episode that covers the distance.
pub fn learn_walker(
    job: &WalkJob<'_>,
    fall: &FallChoice,
    action_time_s: f64,
    seed: u64,
    dir: &Path,
    stop: Option<&AtomicBool>,
    progress: &dyn Progress,
) -> Result<LevelRun<WalkerFile>> {
    let mut level = WalkLevel::new(job.robot, job.preset, job.library, fall, action_time_s);
    let plan = LevelPlan {
        learner: job.preset.walk_learner(),
        check_every_steps: job.preset.walk_learning.eval_every_steps,
        restart_every_steps: 0,
        seed,
    };
    run_level(&mut level, &plan, dir, stop, progress)
}

/// Whether `dir` holds a finished walker.
pub fn is_walker_dir(dir: &Path) -> bool {
    dir.join(WALKER_FILE).is_file()
}

/// The walker directories of a `walk learn` run, sorted.
pub fn walker_dirs(out: &Path) -> Result<Vec<PathBuf>> {
    let listing = std::fs::read_dir(out).map_err(io("listing the walkers in", out))?;
    let mut dirs = Vec::new();
    for entry in listing {
        let dir = entry.map_err(io("listing the walkers in", out))?.path();
        if dir.is_dir() && is_walker_dir(&dir) {
            dirs.push(dir);
        }
    }
    dirs.sort();
    Ok(dirs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_walker_is_seeded_by_its_action_time_not_its_place_in_the_command() {
        let (_, tuned) = Preset::load("tuned").unwrap();
        let sweep = &tuned.walk_learning.action_times_s;
        assert_eq!(sweep, &[0.10, 0.15, 0.20, 0.25]);
        // The sweep's seeds are what they were (the row in the preset's list), and the
        // same for a time given alone or in another order.
        for (row, &t) in sweep.iter().enumerate() {
            assert_eq!(
                walker_seed(&tuned, 7, t),
                derive_seed_indexed(7, "walker", row as u64)
            );
        }
        assert_ne!(walker_seed(&tuned, 7, 0.25), walker_seed(&tuned, 8, 0.25));
        // A time the preset does not list has a seed of its own, the same wherever
        // it is asked for.
        let other = walker_seed(&tuned, 7, 0.30);
        assert!(sweep.iter().all(|&t| walker_seed(&tuned, 7, t) != other));
        assert_eq!(other, derive_seed_indexed(7, "walker-us", 300_000));
        let (_, gait) = Preset::load("gait").unwrap();
        assert_eq!(
            walker_seed(&gait, 0, 0.15),
            derive_seed_indexed(0, "walker", 0)
        );
    }
}
