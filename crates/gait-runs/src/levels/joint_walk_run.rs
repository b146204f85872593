//! The walk by continuous control in a reproduction: learned into
//! `DIR/joint_walk/` ([`crate::levels::joint_walk::learn_joint_walk`]), then tried by the
//! protocol its targets are measured with (`eval walker:DIR --trials N --seconds 30
//! --goal 2.0 --wall-distance 3 --perturb-deg 2`), and summarised with its learning
//! curve for the report. An interrupted step resumes: the learning from its last
//! checkpoint, the trials from scratch (they are written once, whole).

use std::path::Path;
use std::sync::atomic::AtomicBool;

use gait_robot::RobotModel;
use serde::{Deserialize, Serialize};

use crate::eval::trials::{EvalSummary, Gait, TrialConfig, evaluate};
use crate::levels::joint_walk::{
    JointWalkJob, JointWalkResult, JointWalkSettings, learn_joint_walk,
};
use crate::levels::joint_walker::JointWalkerGait;
use crate::runner::error::{Result, ResultExt};
use crate::runner::progress::Progress;
use crate::runner::rundir::{SUMMARY_FILE, write_json};

/// Where a reproduction keeps the walk by continuous control.
pub const JOINT_WALK_RUN_DIR: &str = "joint_walk";

/// The protocol's trials in that folder (an `EvalReport`).
pub const PROTOCOL_TRIALS_FILE: &str = "trials.json";

/// The wall of the protocol, metres ahead of the start.
pub const PROTOCOL_WALL_M: f64 = 3.0;

/// Rows of the learning curve a summary keeps (evenly spaced over the run).
const CURVE_ROWS: usize = 8;

/// The protocol's trials: `trials` of 30 s over 2 m, the start perturbed by up to
/// 2 degrees a joint, from `seed`.
pub fn protocol_trials(trials: usize, seed: u64) -> TrialConfig {
    TrialConfig {
        trials,
        seconds: 30.0,
        goal_distance_m: 2.0,
        start_perturbation_deg: 2.0,
        seed,
        ..TrialConfig::default()
    }
}

/// One row of the learning curve: where PPO stood after `steps`, over the
/// training episodes that ended since the row before.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    /// Environment steps so far.
    pub steps: u64,
    /// Wall time of the learning so far, seconds.
    pub wall_s: f64,
    /// Training episodes that ended since the row before.
    #[serde(default)]
    pub episodes: u64,
    /// Their mean length, control steps (none if none ended).
    pub mean_length: Option<f64>,
    /// Their mean return.
    pub mean_return: Option<f64>,
}

/// What the step measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointWalkRunSummary {
    /// The learning's result (its checks, the kept one).
    pub result: JointWalkResult,
    /// Wall time of the learning, seconds (its metrics' last line; none without one).
    pub learn_wall_s: Option<f64>,
    /// The protocol's trials as run.
    pub protocol: TrialConfig,
    /// Their summary (ground truth).
    pub trials: EvalSummary,
    /// The learning curve, a few rows.
    pub curve: Vec<CurvePoint>,
    /// A command walker's moves and tracking table (`walk commands`, the
    /// protocol's count of trials each); none for the walk straight on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub commands: Option<crate::levels::command_walker::CommandsReport>,
    /// A command walker's `goto` under the geometric controller (the preset's
    /// `[goto]`, the protocol's count of markers); none for the walk straight on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goto: Option<crate::levels::goto::TaskSummary>,
}

/// A command walker's `goto` trials in its folder (a `TaskReport`).
pub const GOTO_TRIALS_FILE: &str = "goto.json";

/// The learning curve of the PPO metrics in `walker` (none for another learner):
/// eight rows, each over an eighth of the iterations, its episodes' means
/// weighted by how many ended in each iteration (an iteration ends a few).
pub fn learning_curve(walker: &Path) -> Result<Vec<CurvePoint>> {
    let path = walker.join(gait_learn::ppo::PPO_METRICS_FILE);
    if !path.is_file() {
        return Ok(Vec::new());
    }
    let text =
        std::fs::read_to_string(&path).map_err(crate::runner::error::io("reading", &path))?;
    let mut rows = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let row: CurvePoint = serde_json::from_str(line).map_err(|e| crate::RunError::Parse {
            what: "invalid PPO metrics line",
            path: path.clone(),
            message: format!("line {}: {e}", k + 1),
        })?;
        rows.push(row);
    }
    let n = rows.len();
    let segments = CURVE_ROWS.min(n);
    Ok((1..=segments)
        .map(|i| {
            let part = &rows[(i - 1) * n / segments..i * n / segments];
            let last = part.last().expect("a segment holds a row");
            let episodes: u64 = part.iter().map(|r| r.episodes).sum();
            let mean = |f: fn(&CurvePoint) -> Option<f64>| {
                (episodes > 0).then(|| {
                    let sum: f64 = part
                        .iter()
                        .map(|r| f(r).unwrap_or(0.0) * r.episodes as f64)
                        .sum();
                    sum / episodes as f64
                })
            };
            CurvePoint {
                steps: last.steps,
                wall_s: last.wall_s,
                episodes,
                mean_length: mean(|r| r.mean_length),
                mean_return: mean(|r| r.mean_return),
            }
        })
        .collect())
}

/// Learns the joint walk of `job` (or reads it back), runs the protocol's `trials`
/// on it, and writes its trials and summary beside the walker.
pub fn joint_walk_of_run(
    job: &JointWalkJob<'_>,
    trials: usize,
    stop: Option<&AtomicBool>,
    progress: &dyn Progress,
) -> Result<JointWalkRunSummary> {
    let result = learn_joint_walk(job, stop, progress)?.into_result();
    let walker = job.out.join(crate::levels::joint_walk::JOINT_WALKER_DIR);
    let mut gait = JointWalkerGait::load(&walker, job.robot)?;
    let sim = gait_sim::SimConfig {
        wall_distance_m: PROTOCOL_WALL_M,
        ..job.preset.sim.clone()
    };
    let protocol = protocol_trials(trials, job.seed);
    progress.stage("joint walk: the protocol's trials", trials as u64, "trials");
    let report = evaluate(&mut gait, job.robot, &sim, &protocol, &mut |_| {
        progress.inc(1)
    })
    .context("the walk by continuous control's trials")?;
    progress.finish();
    write_json(&job.out.join(PROTOCOL_TRIALS_FILE), &report)?;
    let curve = learning_curve(&walker)?;
    let (commands, goto) = if job.settings.task.commands.is_some() {
        let (commands, goto) = command_measures(job, &walker, trials, progress)?;
        (Some(commands), Some(goto))
    } else {
        (None, None)
    };
    let summary = JointWalkRunSummary {
        result,
        learn_wall_s: curve.last().map(|c| c.wall_s),
        protocol,
        trials: report.summary,
        curve,
        commands,
        goto,
    };
    write_json(&job.out.join(SUMMARY_FILE), &summary)?;
    Ok(summary)
}

/// A command walker's measures: its moves and tracking table
/// ([`crate::levels::command_walker::measure_commands`], `trials` each, 10 s a tracking
/// row, the zero command 30 s) written to `commands.json`, and `goto` over it
/// (`trials` markers, the preset's `[goto]`) to [`GOTO_TRIALS_FILE`].
fn command_measures(
    job: &JointWalkJob<'_>,
    walker: &Path,
    trials: usize,
    progress: &dyn Progress,
) -> Result<(
    crate::levels::command_walker::CommandsReport,
    crate::levels::goto::TaskSummary,
)> {
    use crate::levels::command_walker::{
        COMMANDS_FILE, STILL_SECONDS, commands_trials, measure_commands,
    };
    let sim = gait_sim::SimConfig {
        wall_distance_m: JointWalkerGait::load(walker, job.robot)?
            .wall_distance_m()
            .unwrap_or(job.preset.sim.wall_distance_m),
        ..job.preset.sim.clone()
    };
    let base = TrialConfig {
        trials,
        seconds: 10.0,
        seed: job.seed,
        start_perturbation_deg: 2.0,
        ..TrialConfig::default()
    };
    progress.stage(
        "command walker: the moves and the tracking",
        commands_trials(&base) as u64,
        "trials",
    );
    let commands = measure_commands(walker, job.robot, &sim, &base, 10.0, STILL_SECONDS, &|| {
        progress.inc(1)
    })
    .context("the command walker's moves and tracking")?;
    progress.finish();
    write_json(&job.out.join(COMMANDS_FILE), &commands)?;
    progress.stage("command walker: goto", trials as u64, "markers");
    let goto = crate::levels::command_goto::evaluate_command_goto(
        walker,
        job.robot,
        &sim,
        &job.preset.table::<crate::levels::goto::GotoConfig>()?,
        &Default::default(),
        trials,
        job.seed,
        base.start_perturbation_deg,
        &mut |_| progress.inc(1),
    )
    .context("goto over the command walker")?;
    progress.finish();
    write_json(&job.out.join(GOTO_TRIALS_FILE), &goto)?;
    Ok((commands, goto.summary))
}

/// The reproduction's step: the preset's `[joint_walk]` learned in `out/joint_walk/`
/// and tried; the summary read back when an earlier run wrote it with the same
/// protocol.
#[allow(clippy::too_many_arguments)]
pub fn reproduce_joint_walk(
    out: &Path,
    robot: &RobotModel,
    preset: &crate::runner::preset::Preset,
    preset_name: &str,
    settings: &JointWalkSettings,
    seed: u64,
    trials: usize,
    stop: Option<&AtomicBool>,
    progress: &dyn Progress,
) -> Result<(JointWalkRunSummary, bool)> {
    let dir = out.join(JOINT_WALK_RUN_DIR);
    let file = dir.join(SUMMARY_FILE);
    if file.is_file() {
        let done: JointWalkRunSummary = crate::runner::rundir::read_summary(&file)?;
        if done.protocol == protocol_trials(trials, seed) {
            return Ok((done, true));
        }
    }
    let job = JointWalkJob {
        robot,
        preset,
        preset_name,
        settings,
        seed,
        out: &dir,
    };
    Ok((joint_walk_of_run(&job, trials, stop, progress)?, false))
}

/// The report's section of a run directory's walk by continuous control.
pub fn joint_walk_md(s: &JointWalkRunSummary) -> String {
    let mut md = String::new();
    let t = &s.trials;
    let p = &s.protocol;
    let opt = crate::eval::trials::opt;
    md.push_str(&format!(
        "A policy every 20 ms sending each leg joint a target, learned by PPO in {} environment steps ({} s of wall time). Its kept check: {}. The protocol's trials: {} of {} s over {} m, the wall {} m ahead, the start perturbed by up to {}° a joint (ground truth):\n\n",
        s.result.steps,
        opt(s.learn_wall_s, 0),
        s.result.kept.map_or("none covered the goal".to_owned(), |k| format!(
            "{:.2} m in {:.1} s ({:.1} cm/s)",
            k.forward_m,
            k.seconds,
            100.0 * k.speed_m_s
        )),
        t.trials,
        p.seconds,
        p.goal_distance_m,
        PROTOCOL_WALL_M,
        p.start_perturbation_deg
    ));
    md.push_str(
        "| reached 2 m | falls | speed to the goal (cm/s) | max yaw (°) | cost of transport |\n",
    );
    md.push_str("| --- | --- | --- | --- | --- |\n");
    md.push_str(&format!(
        "| {}/{} | {} | {} | {:.1} | {} |\n\n",
        t.reached_goal,
        t.trials,
        t.falls,
        opt(t.goal_speed_cm_s, 1),
        t.max_yaw_deg,
        opt(t.cost_of_transport, 2)
    ));
    if !s.curve.is_empty() {
        md.push_str("The learning curve (training episodes on randomised physics):\n\n");
        md.push_str(
            "| steps | wall time (s) | episodes ended | mean episode length | mean return |\n",
        );
        md.push_str("| --- | --- | --- | --- | --- |\n");
        for c in &s.curve {
            md.push_str(&format!(
                "| {} | {:.0} | {} | {} | {} |\n",
                c.steps,
                c.wall_s,
                c.episodes,
                opt(c.mean_length, 0),
                opt(c.mean_return, 0)
            ));
        }
        md.push('\n');
    }
    if let Some(c) = &s.commands {
        md.push_str("As a command walker:\n\n");
        md.push_str(&crate::levels::command_walker::commands_md(c));
        md.push('\n');
    }
    if let Some(g) = &s.goto {
        md.push_str(&format!(
            "The `goto` task over it, a geometric controller choosing its commands (the DQN task's markers): {}/{} markers reached by ground truth, {} falls, {} s a success on average, {:.1} cm and {:.1}° off at the end on average.\n\n",
            g.successes,
            g.trials,
            g.falls,
            opt(g.mean_time_s, 1),
            100.0 * g.mean_final_distance_m,
            g.mean_heading_error_deg
        ));
    }
    md
}
