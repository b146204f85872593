//! `gaitlab activity learn NAME`: a level-2 activity beyond walking forward (walk
//! backward, side steps, turns in place, sitting down, standing up, the hello
//! gesture) over a pose library, then its trials; `gaitlab activity mirror DIR`: a
//! learned activity's mirror image, then its trials.

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::{Args, Subcommand};
use gait_runs::activity::{ActivityJob, ActivitySummary, MirrorJob, mirror_activity, run_activity};
use gait_runs::eval::EvalSummary;
use gait_runs::fall::given_fall_module;
use gait_runs::prelude::{Activity, Measure, PoseLibrary};
use gait_runs::walk_run::walk_library;

use crate::progress::Bars;

/// Options of `gaitlab activity`.
#[derive(Args, Debug)]
pub struct ActivityArgs {
    #[command(subcommand)]
    step: ActivityStep,
}

#[derive(Subcommand, Debug)]
enum ActivityStep {
    /// Learn an activity with the poses of a library: walk_forward, walk_backward,
    /// side_left, side_right, turn_left, turn_right, sit_down, stand_up, hello (the
    /// preset's `[activity.NAME]`). A level-3 task acts with a folder of them.
    /// `--steps` overrides walk_dqn.total_steps.
    Learn(LearnArgs),
    /// The mirror image of a learned activity, made, not learned again: a left
    /// turn's is a right turn, a left side step's a right one, any other
    /// activity's its own reflection. Its network sees the world mirrored and
    /// commands each pose's mirror image (the robot's `[mirror]`); then its trials,
    /// as `learn` runs them.
    Mirror(MirrorArgs),
}

#[derive(Args, Debug)]
struct MirrorArgs {
    /// The activity directory to mirror (written by `activity learn`).
    dir: PathBuf,
    /// The new activity directory; a finished one of the same mirror is read back
    /// (remove it to mirror a source learned again).
    #[arg(long)]
    out: PathBuf,
    /// Preset of the trials' simulation (`[sim]`).
    #[arg(long, default_value = "gait")]
    preset: String,
    /// Root seed of the trials.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Trials of the harder test (random start perturbation and sensor noise).
    #[arg(long, default_value_t = 100)]
    robust_trials: usize,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
struct LearnArgs {
    /// The activity: walk_forward, walk_backward, side_left, side_right, turn_left,
    /// turn_right.
    name: String,
    /// The pose library (poses.toml of `gaitlab poses learn`).
    #[arg(long)]
    poses: PathBuf,
    /// Trials of the harder test (random start perturbation and sensor noise).
    #[arg(long, default_value_t = 100)]
    robust_trials: usize,
    /// The preset (it must have `[activity.NAME]`; `--steps` overrides
    /// walk_dqn.total_steps), seed, run directory (runs/activity-NAME-...), ...
    #[command(flatten)]
    run: super::LearnOptions,
}

/// Runs `gaitlab activity ...`.
pub fn run(robot_path: &Path, args: &ActivityArgs) -> Result<()> {
    match &args.step {
        ActivityStep::Learn(a) => learn(robot_path, a),
        ActivityStep::Mirror(a) => mirror(robot_path, a),
    }
}

fn mirror(robot_path: &Path, a: &MirrorArgs) -> Result<()> {
    let robot = super::load_robot(robot_path)?;
    let (name, preset) = gait_runs::preset::Preset::load(&a.preset)?;
    let summary = mirror_activity(
        MirrorJob {
            robot: &robot,
            preset: &preset,
            preset_name: &name,
            from: &a.dir,
            out: &a.out,
            seed: a.seed,
            robust_trials: a.robust_trials,
        },
        &Bars::new(a.json),
    )?;
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
        return Ok(());
    }
    print_summary(&summary, &a.out);
    Ok(())
}

fn learn(robot_path: &Path, a: &LearnArgs) -> Result<()> {
    let Some(activity) = Activity::parse(&a.name) else {
        anyhow::bail!(
            "activity {:?}: unknown; the activities are {}",
            a.name,
            Activity::names()
        );
    };
    let robot = super::load_robot(robot_path)?;
    let (name, preset) = super::preset_with_steps(&a.run.preset, a.run.steps, "--steps", |p| {
        &mut p.walk_dqn.total_steps
    })?;
    // The activity's table is checked before anything is read or written.
    let task = gait_runs::activity::activity_task(&preset, activity)?;
    let full = PoseLibrary::load(&a.poses, &robot)?;
    let (library, unfound) = walk_library(full, &preset, &a.poses)?;
    if !unfound.is_empty() && !a.run.json {
        eprintln!(
            "the activity acts on the {} poses level 1 found; not found, left out: {unfound:?}",
            library.pose.len()
        );
    }
    if !task.poses.is_empty() && !a.run.json {
        let listed: Vec<u8> = task
            .action_mask(&library)?
            .allowed()
            .map(|k| library.pose[k].id)
            .collect();
        eprintln!(
            "[activity.{activity}] poses: it commands {} of the library's poses, {listed:?}",
            listed.len()
        );
    }
    let out = a.run.out_dir(&format!("activity-{activity}"), &name);
    let fall_module = given_fall_module(a.run.fall_module.as_deref(), &robot)?;
    let stop = super::stop_flag();
    let run = run_activity(
        ActivityJob {
            robot: &robot,
            preset: &preset,
            preset_name: &name,
            activity,
            library: &library,
            library_path: &a.poses,
            seed: a.run.seed,
            out: &out,
            fall_module,
            robust_trials: a.robust_trials,
            stop: Some(&stop),
        },
        &Bars::new(a.run.json),
    )?;
    if a.run.json {
        outln!("{}", serde_json::to_string_pretty(&run.summary)?);
        return Ok(());
    }
    print_summary(&run.summary, &out);
    Ok(())
}

fn trials_line(what: &str, s: &EvalSummary, activity: Activity) -> String {
    let mean_time = s
        .mean_time_to_goal_s
        .map_or("-".to_owned(), |t| format!("{t:.2} s"));
    // What the activity measures beside the time: its speed and the angle turned (a
    // walk, a turn), the torso's height (a posture), the strokes (the gesture).
    let measure = match activity.measure() {
        Measure::Strokes => format!("{:.1} strokes on average", s.mean_strokes),
        Measure::Height { .. } => format!(
            "the torso {:.1} cm above the feet at the end on average",
            100.0 * s.mean_torso_height_m
        ),
        Measure::Angle | Measure::Distance => {
            let speed = if activity.turns() {
                s.turn_rate_deg_s
                    .map_or("rate -".to_owned(), |r| format!("rate {r:.1} deg/s"))
            } else {
                s.goal_speed_cm_s
                    .map_or("speed -".to_owned(), |v| format!("speed {v:.2} cm/s"))
            };
            format!("{speed}, turned {:.1}° on average", s.mean_turned_deg)
        }
    };
    format!(
        "  {what}: reached {}/{}, falls {}, mean time {mean_time}, {measure}, drift up to {:.1} cm",
        s.reached_goal,
        s.trials,
        s.falls,
        100.0 * s.max_drift_m
    )
}

/// One line of what an activity reached in its harder trials.
pub fn summary_line(s: &gait_runs::activity::ActivitySummary) -> String {
    format!(
        "{}: {}{}",
        s.activity,
        s.goal_words(),
        trials_line("", &s.robust, s.activity)
    )
}

/// Prints what an `activity learn` (or `mirror`) run reached and where its files
/// went.
pub fn print_summary(s: &ActivitySummary, out: &Path) {
    outln!(
        "{}: {} at {} s a pose, {} environment steps, {:.1} s",
        s.activity,
        s.goal_words(),
        s.action_time_s,
        s.env_steps,
        s.wall_seconds
    );
    if let Some(from) = &s.mirror_of {
        outln!(
            "  the mirror image of the activity in {from} (its learning figures are that one's)"
        );
    }
    match (s.reached, s.time_to_goal_s) {
        (true, Some(t)) => outln!(
            "  kept greedy episode: the goal in {t:.2} s with poses {:?}",
            s.poses_used
        ),
        _ => outln!(
            "  no greedy episode reached the goal; the kept one came {}",
            s.kept_words().unwrap_or_else(|| "-".to_owned())
        ),
    }
    let from = format!("trials from {}", s.activity.kind().starts_from());
    outln!("{}", trials_line(&from, &s.trials, s.activity));
    outln!("{}", trials_line("harder trials", &s.robust, s.activity));
    outln!(
        "{} {}/summary.json, trials.json, trials_robust.json, replay.html and walker/ (run it with `gaitlab eval activity:{}`)",
        super::wrote(),
        out.display(),
        out.display()
    );
}
