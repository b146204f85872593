//! `gaitlab task learn goto`: level 3, a task learned from activities.

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::{Args, Subcommand};
use gait_runs::fall::given_fall_module;
use gait_runs::goto::{GotoConfig, TaskJob, TaskReport, TaskRunSummary, run_task};

use crate::progress::Bars;

/// Options of `gaitlab task`.
#[derive(Args, Debug)]
pub struct TaskArgs {
    #[command(subcommand)]
    step: TaskStep,
}

#[derive(Subcommand, Debug)]
enum TaskStep {
    /// Learn a task whose actions are learned activities: `goto` (reach a random
    /// marker and face a given heading there). `--steps` overrides goto.total_steps.
    Learn(LearnArgs),
}

#[derive(Args, Debug)]
struct LearnArgs {
    /// The task: goto.
    name: String,
    /// The folder of learned activities: one `gaitlab activity learn` run a
    /// subfolder, named by its activity (`walk_forward/`, `turn_left/`, ...).
    #[arg(long)]
    activities: PathBuf,
    /// Trials after learning (random markers, the start perturbed by up to 2° a
    /// joint, judged by ground truth).
    #[arg(long, default_value_t = 20)]
    trials: usize,
    /// The preset (its `[goto]` is the task; `--steps` overrides goto.total_steps),
    /// seed, run directory (runs/task-goto-...), ...
    #[command(flatten)]
    run: super::LearnOptions,
}

/// Runs `gaitlab task ...`.
pub fn run(robot_path: &Path, args: &TaskArgs) -> Result<()> {
    match &args.step {
        TaskStep::Learn(a) => learn(robot_path, a),
    }
}

fn learn(robot_path: &Path, a: &LearnArgs) -> Result<()> {
    if a.name != "goto" {
        anyhow::bail!("task {:?}: unknown; the tasks are: goto", a.name);
    }
    let robot = super::load_robot(robot_path)?;
    let (name, preset) = super::preset_with_table_steps(
        &a.run.preset,
        a.run.steps,
        "--steps",
        |g: &mut GotoConfig| &mut g.total_steps,
    )?;
    let out = a.run.out_dir("task-goto", &name);
    let fall_module = given_fall_module(a.run.fall_module.as_deref(), &robot)?;
    let stop = super::stop_flag();
    let (summary, report) = run_task(
        TaskJob {
            robot: &robot,
            preset: &preset,
            preset_name: &name,
            // Recorded absolute in the task's files: a task learned from a relative
            // path is run by `eval task:DIR` from any directory.
            activities: &gait_runs::rundir::absolute(&a.activities),
            seed: a.run.seed,
            out: &out,
            fall_module,
            trials: a.trials,
            stop: Some(&stop),
        },
        &Bars::new(a.run.json),
    )?;
    if a.run.json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
        return Ok(());
    }
    print_summary(&summary, &report, &out);
    Ok(())
}

fn print_summary(s: &TaskRunSummary, r: &TaskReport, out: &Path) {
    let names: Vec<&str> = s.actions.iter().map(|a| a.name()).collect();
    outln!(
        "goto over {} ({}): {} environment steps, {:.1} s",
        s.activities,
        names.join(", "),
        s.env_steps,
        s.wall_seconds
    );
    match s.kept_reached {
        Some([reached, tried]) => {
            outln!("  kept greedy check: {reached} of {tried} markers reached")
        }
        None => outln!("  no greedy check reached a marker"),
    }
    print_task_summary(r);
    outln!(
        "{} {}/summary.json, trials.json, replay.html and task/ (run it with `gaitlab eval task:{}`)",
        super::wrote(),
        out.display(),
        out.display()
    );
}

/// The summary line of a task's trials.
pub fn print_task_summary(r: &TaskReport) {
    let t = &r.summary;
    outln!(
        "  {}: {}/{} markers reached by ground truth ({} by the robot's own account), falls {}, mean time {}, final distance {:.1} cm and heading error {:.1}° on average",
        r.task,
        t.successes,
        t.trials,
        t.reached_by_estimate,
        t.falls,
        t.mean_time_s
            .map_or("-".to_owned(), |v| format!("{v:.1} s")),
        100.0 * t.mean_final_distance_m,
        t.mean_heading_error_deg
    );
}
