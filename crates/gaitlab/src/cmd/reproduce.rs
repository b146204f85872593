//! `gaitlab reproduce`: the whole paper in one command (fall module, 12 poses, the
//! action-time sweep, the baseline), then the report; and `gaitlab report DIR`.
//!
//! The steps run in this process (`gait_runs::reproduce`), each into its own
//! subfolder, so an interrupted reproduction resumes where it stopped when the same
//! command is run again.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use gait_runs::reproduce::{Event, ReproduceJob, reproduce};
use gait_runs::rundir::default_dir;

use crate::progress::Bars;

/// Options of `gaitlab reproduce`.
#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// Preset (name in presets/ or a path).
    #[arg(long, default_value = "paper")]
    preset: String,
    /// Root seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Run directory (default runs/reproduce-<preset>-seed<seed>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Environment steps per pose (default: the preset's).
    #[arg(long)]
    pose_steps: Option<u64>,
    /// Environment steps per walker (default: the preset's).
    #[arg(long)]
    walk_steps: Option<u64>,
    /// Trials of the harder walk test (perturbed start, sensor noise).
    #[arg(long, default_value_t = 100)]
    robust_trials: usize,
    /// Trials of the baseline per mode.
    #[arg(long, default_value_t = 10)]
    baseline_trials: usize,
    /// Trials a pose of the randomised verify (step command, 5 s hold, servos within
    /// ±10 %, noise), run for a preset whose poses are learned against it.
    #[arg(long, default_value_t = gait_runs::reproduce::REPRODUCE_TRIALS)]
    verify_trials: usize,
    /// What the robot walks on, in training, checks and trials: a shipped terrain
    /// by name (`gaitlab info` lists them) or a terrain file; default the preset's
    /// `[sim] terrain`, the flat floor. `walk_learning.train_terrains` draws
    /// training episodes' terrains instead.
    #[arg(long)]
    terrain: Option<String>,
}

/// Options of `gaitlab report`.
#[derive(Args, Debug)]
pub struct ReportArgs {
    /// A `gaitlab reproduce` run directory.
    dir: PathBuf,
}

/// Runs `gaitlab reproduce`.
pub fn run(robot_path: &Path, a: &ReproduceArgs) -> Result<()> {
    let robot = super::load_robot(robot_path)?;
    let (name, mut preset) =
        super::preset_with_steps(&a.preset, a.pose_steps, "--pose-steps", |p| {
            &mut p.dqn.total_steps
        })?;
    if let Some(t) = &a.terrain {
        preset.sim.terrain = gait_runs::data::load_terrain(t)?;
    }
    if let Some(n) = a.walk_steps {
        if n == 0 {
            bail!("--walk-steps 0: give at least one environment step");
        }
        preset.walk_dqn.total_steps = n;
        preset
            .validate_learners()
            .with_context(|| format!("--walk-steps {n}"))?;
    }
    if a.robust_trials > 10_000 {
        bail!("--robust-trials {}: at most 10000", a.robust_trials);
    }
    if !(1..=10_000).contains(&a.baseline_trials) {
        bail!(
            "--baseline-trials {}: give 1 to 10000 trials",
            a.baseline_trials
        );
    }
    // Absolute, so that every step's directory and the paths its files record are
    // the same whatever spelling of it (`out`, `./out`, `/abs/out`) resumes the run.
    let out = gait_runs::rundir::absolute(
        &a.out
            .clone()
            .unwrap_or_else(|| default_dir("reproduce", &name, a.seed)),
    );
    let stop = super::stop_flag();
    let job = ReproduceJob {
        robot: &robot,
        preset: &preset,
        preset_name: &name,
        seed: a.seed,
        out: &out,
        robust_trials: a.robust_trials,
        baseline_trials: a.baseline_trials,
        verify_trials: a.verify_trials,
        stop: Some(&stop),
    };
    let bars = Bars::new(false);
    // Each step's tables as it ends, as its own command prints them.
    let run = reproduce(&job, &bars, &mut |event| match event {
        Event::Begin(what) => eprintln!("== {what}"),
        Event::Fall(report, read_back) => {
            if read_back {
                outln!("fall module read back from {}", out.join("fall").display());
            }
            // Printing to standard output does not fail here but on a closed pipe.
            let _ = super::fall::print_report(report, false);
        }
        Event::Poses(run) => super::poses::print_summary(run, &out.join("poses")),
        Event::RobustVerify(v) => {
            outln!("Level 1: the poses under randomised servos and noise\n");
            out!("{}", gait_runs::report::robust_table(v));
        }
        Event::Walk(run) => super::walk::print_summary(run, &out.join("walk")),
        Event::Cycles(rows) => {
            outln!("The walkers' gait cycles, open-loop\n");
            out!("{}", gait_runs::report::cycle_table(rows));
        }
        Event::Ablations(rows) => {
            for row in rows {
                for w in &row.summary.walkers {
                    outln!(
                        "ablation {:.2} s {}: goal {} in training ({}), {}/{} trials reached it, {} falls; robust trials {} falls of {} ({})",
                        w.action_time_s,
                        row.ablation.label(),
                        if w.reached { "reached" } else { "not reached" },
                        w.time_to_goal_s
                            .map_or("-".to_owned(), |t| format!("{t:.3} s")),
                        w.trials_reached,
                        w.trials,
                        w.falls,
                        w.robust_falls,
                        w.robust_trials,
                        row.ablation.dir(&out).display(),
                    );
                }
            }
        }
        Event::Baseline(run) => super::baseline::print_summary(run, &out.join("baseline")),
        Event::Robustness(table, read_back) => {
            let falls: usize = table.cells.iter().map(|c| c.falls).sum();
            let trials: usize = table.cells.iter().map(|c| c.trials).sum();
            outln!(
                "robustness: {} gaits on {} conditions, {falls} falls in {trials} trials{}; wrote {}",
                table.gaits.len(),
                table.conditions.len(),
                if read_back { " (read back)" } else { "" },
                out.join(gait_runs::robustness::ROBUSTNESS_DIR).display()
            );
        }
        Event::Activities(done) => {
            for s in done {
                outln!("{}", super::activity::summary_line(s));
            }
        }
        Event::Task(s) => outln!(
            "goto: {}/{} markers reached by ground truth, {} falls; wrote {}",
            s.trials.successes,
            s.trials.trials,
            s.trials.falls,
            out.join(gait_runs::reproduce::TASK_RUN_DIR).display()
        ),
        Event::JointWalk(s, read_back) => outln!(
            "walk by continuous control: {}/{} trials reached 2 m, {} falls, {} cm/s, max yaw {:.1}°{}; wrote {}",
            s.trials.reached_goal,
            s.trials.trials,
            s.trials.falls,
            s.trials
                .goal_speed_cm_s
                .map_or("-".to_owned(), |v| format!("{v:.1}")),
            s.trials.max_yaw_deg,
            if read_back { " (read back)" } else { "" },
            out.join(gait_runs::joint_walk_run::JOINT_WALK_RUN_DIR)
                .display()
        ),
    })?;
    outln!("{}", run.report);
    // The steps' folders this run has (the robustness table only where the preset asks).
    let parts: Vec<&str> = [
        "fall",
        "poses",
        "walk",
        "baseline",
        "robustness",
        "activities",
        "goto",
        "joint_walk",
    ]
    .into_iter()
    .filter(|d| out.join(d).is_dir())
    .collect();
    outln!(
        "reproduced in {:.1} s; wrote {} (the tables), {} (the tables and figures, one page), {}/{{{}}}/ and {} 3D replays (replay*.html)",
        run.wall_s,
        run.report_file.display(),
        run.report_file
            .with_file_name(gait_runs::report_html::REPORT_HTML_FILE)
            .display(),
        out.display(),
        parts.join(","),
        run.replays.len()
    );
    Ok(())
}

/// Runs `gaitlab report DIR`.
pub fn report(a: &ReportArgs) -> Result<()> {
    let md = gait_runs::report_html::write_run_reports(&a.dir)?;
    outln!("{md}");
    outln!(
        "wrote {} and {}",
        a.dir.join(gait_runs::reproduce::REPORT_FILE).display(),
        a.dir
            .join(gait_runs::report_html::REPORT_HTML_FILE)
            .display()
    );
    Ok(())
}
