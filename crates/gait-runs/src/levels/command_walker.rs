//! The command walker's moves and tracking: the activities of level 2 done by one
//! learned walker holding one velocity command each (`eval walker:DIR --activity
//! NAME`), measured by the activities' own goals, and how closely it follows
//! commands over its range (`walk commands DIR`).

use gait_robot::RobotModel;
use gait_sim::SimConfig;
use gait_tasks::Activity;
use gait_tasks::activity::{
    SIDE_LEFT, SIDE_RIGHT, TURN_LEFT, TURN_RIGHT, WALK_BACKWARD, WALK_FORWARD,
};
use serde::{Deserialize, Serialize};

use crate::eval::trials::{ActivityGoal, EvalSummary, TrialConfig, TrialResult, evaluate};
use crate::levels::joint_walker::JointWalkerGait;
use crate::runner::error::{Result, RunError};
use crate::runner::preset::Preset;

/// The six moves a command walker makes, with the command each holds (forward m/s,
/// leftward m/s, turning left rad/s) and the seconds its trials last (the DQN
/// activities' measure, docs/reproduce.md). The commands sit inside the range the
/// walker is judged over (-0.1..0.25 m/s forward, +-0.08 sideways, +-1 rad/s) and
/// ask for the targets: backward 10 cm/s, sideways 8 cm/s, a 90 degree
/// turn within 4 s (at 0.5 rad/s: 3.1 s).
pub const MOVES: [(Activity, [f64; 3], f64); 6] = [
    (WALK_FORWARD, [0.25, 0.0, 0.0], 30.0),
    (WALK_BACKWARD, [-0.1, 0.0, 0.0], 30.0),
    (SIDE_LEFT, [0.0, 0.08, 0.0], 30.0),
    (SIDE_RIGHT, [0.0, -0.08, 0.0], 30.0),
    (TURN_LEFT, [0.0, 0.0, 0.5], 15.0),
    (TURN_RIGHT, [0.0, 0.0, -0.5], 15.0),
];

/// The command a command walker holds for `activity`, and its trials' seconds;
/// None for an activity it does not do (postures, gestures).
pub fn move_of(activity: Activity) -> Option<([f64; 3], f64)> {
    MOVES
        .iter()
        .find(|(a, ..)| *a == activity)
        .map(|&(_, c, s)| (c, s))
}

/// The preset whose `[activity.NAME]` tables set the moves' goals: the one the
/// DQN activities are learned and measured with.
pub const GOAL_PRESET: &str = "gait";

/// The goal of `activity` as the DQN activities' trials measure it (the
/// [`GOAL_PRESET`]'s `[activity.NAME]`), refused for an activity a command walker
/// does not do.
pub fn move_goal(activity: Activity) -> Result<ActivityGoal> {
    if move_of(activity).is_none() {
        let moves: Vec<&str> = MOVES.iter().map(|(a, ..)| a.name()).collect();
        return Err(RunError::argument(
            "--activity",
            activity.name(),
            format!("a command walker walks and turns only: one of {moves:?}"),
        ));
    }
    let (_, preset) = Preset::load(GOAL_PRESET)?;
    Ok(ActivityGoal::of(&preset.activity_task(activity)?))
}

/// The trials of one move: `base`'s trials (count, seed, perturbation, noise)
/// measuring `goal`, each stopped at its goal, `seconds` long.
pub fn move_trials(base: &TrialConfig, goal: &ActivityGoal, seconds: f64) -> TrialConfig {
    TrialConfig {
        seconds,
        stop_at_goal: true,
        ..goal.apply(base.clone(), false)
    }
}

/// One row of a tracking table: a command held over trials, and the velocity
/// achieved (ground truth, in the robot's frame, from a second after the start).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackingRow {
    /// The command: forward m/s, leftward m/s, turning rad/s.
    pub command: [f64; 3],
    /// The trials run.
    pub trials: usize,
    /// Of them, the ones that fell.
    pub falls: usize,
    /// The achieved velocity's mean over the trials that stayed up, per part.
    pub mean: [f64; 3],
    /// Its standard deviation over them, per part.
    pub spread: [f64; 3],
    /// The centre of mass's displacement at the end, mean over the trials that
    /// stayed up, metres (a still command's drift).
    pub displacement_m: f64,
    /// The torso's yaw turned over the trial, unwrapped, mean, degrees.
    pub turned_deg: f64,
}

impl TrackingRow {
    /// Whether each part is within 20 % of the command or `abs` of it
    /// (m/s, m/s, rad/s): the tracking target.
    pub fn within(&self, abs: [f64; 3]) -> [bool; 3] {
        if self.falls >= self.trials {
            return [false; 3];
        }
        std::array::from_fn(|k| {
            let (c, m) = (self.command[k], self.mean[k]);
            (m - c).abs() <= (0.2 * c.abs()).max(abs[k])
        })
    }
}

/// The commands of the tracking table: each part alone over the judged range
/// (forward -0.1..0.25 m/s, sideways +-0.08 m/s, turning +-1 rad/s), and zero.
pub fn tracking_commands() -> Vec<[f64; 3]> {
    let mut commands = vec![[0.0; 3]];
    commands.extend([-0.1, 0.05, 0.1, 0.15, 0.2, 0.25].map(|vx| [vx, 0.0, 0.0]));
    commands.extend([-0.08, -0.04, 0.04, 0.08].map(|vy| [0.0, vy, 0.0]));
    commands.extend([-1.0, -0.5, 0.5, 1.0].map(|wz| [0.0, 0.0, wz]));
    commands
}

/// The tracking row of `command`, from its trials' rows.
pub fn tracking_row(command: [f64; 3], rows: &[TrialResult]) -> TrackingRow {
    let up: Vec<_> = rows
        .iter()
        .filter(|r| !r.fell)
        .filter_map(|r| r.velocity)
        .collect();
    let n = up.len().max(1) as f64;
    // + 0.0: a mean of none is 0, not -0.
    let parts = |v: &crate::eval::trials::TrialVelocity| [v.vx_m_s, v.vy_m_s, v.yaw_rate_rad_s];
    let mean: [f64; 3] = std::array::from_fn(|k| up.iter().map(|v| parts(v)[k]).sum::<f64>() / n);
    let spread = std::array::from_fn(|k| {
        (up.iter()
            .map(|v| (parts(v)[k] - mean[k]).powi(2))
            .sum::<f64>()
            / n)
            .sqrt()
    });
    TrackingRow {
        command,
        trials: rows.len(),
        falls: rows.iter().filter(|r| r.fell).count(),
        mean,
        spread,
        displacement_m: up.iter().map(|v| v.displacement_m).sum::<f64>() / n,
        turned_deg: up.iter().map(|v| v.turned_total_deg).sum::<f64>() / n,
    }
}

/// One move's measure: its activity, command, and the summary of its trials.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MoveResult {
    /// The activity.
    pub activity: Activity,
    /// The command held.
    pub command: [f64; 3],
    /// The trials' seconds.
    pub seconds: f64,
    /// The trials' summary (as the activities' trials summarise).
    pub summary: EvalSummary,
    /// The achieved velocity's mean over the trials that stayed up.
    pub mean_velocity: [f64; 3],
}

/// What `walk commands` measures of a command walker: its six moves and its
/// tracking table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CommandsReport {
    /// The walker measured.
    pub walker: String,
    /// The trials' settings (count, seed, perturbation) every row shares.
    pub trials: TrialConfig,
    /// The seconds a tracking row's trials last.
    pub tracking_seconds: f64,
    /// The seconds the zero command's trials last (its drift is over them).
    pub still_seconds: f64,
    /// Each of [`MOVES`] by its goal.
    pub moves: Vec<MoveResult>,
    /// Each of [`tracking_commands`], held.
    pub tracking: Vec<TrackingRow>,
}

/// The file `walk commands` writes into the walker's run directory.
pub const COMMANDS_FILE: &str = "commands.json";

/// The seconds the zero command is held in the tracking table by default: the
/// drift target is over 30 s.
pub const STILL_SECONDS: f64 = 30.0;

/// One measurement `walk commands` makes: a move, or a tracking row.
#[derive(Debug, Clone, Copy)]
enum Job {
    Move(usize),
    Track([f64; 3]),
}

/// Measures the command walker in `dir`: [`MOVES`] by their goals and
/// [`tracking_commands`] held for `tracking_seconds` (the zero command
/// `still_seconds`), each over `base`'s trials in `sim`, the rows measured side
/// by side on rayon's threads (each row's trials in order, so the figures do not
/// depend on the threads). `progress` is called after each trial.
pub fn measure_commands(
    dir: &std::path::Path,
    robot: &RobotModel,
    sim: &SimConfig,
    base: &TrialConfig,
    tracking_seconds: f64,
    still_seconds: f64,
    progress: &(dyn Fn() + Sync),
) -> Result<CommandsReport> {
    use rayon::prelude::*;
    // A bad walker or goal fails before any trial.
    JointWalkerGait::load(dir, robot)?.command_walker("`walk commands`")?;
    let goals = (MOVES.iter())
        .map(|(a, ..)| move_goal(*a))
        .collect::<Result<Vec<_>>>()?;
    let jobs: Vec<Job> = (0..MOVES.len())
        .map(Job::Move)
        .chain(tracking_commands().into_iter().map(Job::Track))
        .collect();
    enum Done {
        Move(MoveResult),
        Track(TrackingRow),
    }
    let done = jobs
        .par_iter()
        .map(|&job| -> Result<Done> {
            let mut tick = |_: &TrialResult| progress();
            match job {
                Job::Move(k) => {
                    let (activity, command, seconds) = MOVES[k];
                    let mut gait =
                        JointWalkerGait::load(dir, robot)?.with_activity(goals[k], command)?;
                    let config = move_trials(base, &goals[k], seconds);
                    let report = evaluate(&mut gait, robot, sim, &config, &mut tick)?;
                    Ok(Done::Move(MoveResult {
                        activity,
                        command,
                        seconds,
                        mean_velocity: tracking_row(command, &report.rows).mean,
                        summary: report.summary,
                    }))
                }
                Job::Track(command) => {
                    let mut gait = JointWalkerGait::load(dir, robot)?.with_command(command)?;
                    let seconds = if command == [0.0; 3] {
                        still_seconds
                    } else {
                        tracking_seconds
                    };
                    let config = TrialConfig {
                        seconds,
                        ..base.clone()
                    };
                    let report = evaluate(&mut gait, robot, sim, &config, &mut tick)?;
                    Ok(Done::Track(tracking_row(command, &report.rows)))
                }
            }
        })
        .collect::<Result<Vec<_>>>()?;
    let (mut moves, mut tracking) = (Vec::new(), Vec::new());
    for d in done {
        match d {
            Done::Move(m) => moves.push(m),
            Done::Track(t) => tracking.push(t),
        }
    }
    Ok(CommandsReport {
        walker: dir.display().to_string(),
        trials: base.clone(),
        tracking_seconds,
        still_seconds,
        moves,
        tracking,
    })
}

/// The trials [`measure_commands`] runs: `base`'s count for each of the moves and
/// the tracking rows.
pub fn commands_trials(base: &TrialConfig) -> usize {
    base.trials * (MOVES.len() + tracking_commands().len())
}

/// `report`'s moves and tracking as two Markdown tables.
pub fn commands_md(report: &CommandsReport) -> String {
    use std::fmt::Write;
    let opt = |v: Option<f64>, unit: &str| v.map_or("-".to_owned(), |v| format!("{v:.2}{unit}"));
    let mut md = format!(
        "The moves of {} ({} trials each, the start perturbed by up to {}° a joint; each stops at its goal, as the DQN activities' trials):\n\n",
        report.walker, report.trials.trials, report.trials.start_perturbation_deg
    );
    md.push_str("| move | command (vx, vy, yaw rate) | reached | falls | mean time to goal | speed or turn rate | achieved velocity | feet's drift |\n");
    md.push_str("| --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for m in &report.moves {
        let s = &m.summary;
        let [cx, cy, cw] = m.command;
        let [vx, vy, vw] = m.mean_velocity;
        let achieved = if s.falls >= s.trials {
            "-".to_owned()
        } else {
            format!("{vx:+.3}, {vy:+.3}, {vw:+.2}")
        };
        let rate = if m.activity.turns() {
            opt(s.turn_rate_deg_s, " °/s")
        } else {
            opt(s.goal_speed_cm_s, " cm/s")
        };
        let _ = writeln!(
            md,
            "| {} | {cx:+.2}, {cy:+.2}, {cw:+.2} | {}/{} | {} | {} | {rate} | {achieved} | {:.1} cm |",
            m.activity,
            s.reached_goal,
            s.trials,
            s.falls,
            opt(s.mean_time_to_goal_s, " s"),
            100.0 * s.max_drift_m,
        );
    }
    let _ = write!(
        md,
        "\nTracking ({} trials a command of {} s, the zero command {} s; the velocity in the robot's frame from {} s after the start, mean ± spread over the trials that stayed up; within: 20 % of the command or 2 cm/s, 0.1 rad/s):\n\n",
        report.trials.trials,
        report.tracking_seconds,
        report.still_seconds,
        crate::eval::trials::VELOCITY_SETTLE_S
    );
    md.push_str("| command vx, vy, yaw rate | falls | vx m/s | vy m/s | yaw rate rad/s | within | end from start | turned |\n");
    md.push_str("| --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for t in &report.tracking {
        let [cx, cy, cw] = t.command;
        let ([mx, my, mw], [sx, sy, sw]) = (t.mean, t.spread);
        let within = t.within(TRACKING_TOLERANCE);
        let _ = writeln!(
            md,
            "| {cx:+.2}, {cy:+.2}, {cw:+.2} | {}/{} | {mx:+.3} ± {sx:.3} | {my:+.3} ± {sy:.3} | {mw:+.2} ± {sw:.2} | {} | {:.1} cm | {:+.0}° |",
            t.falls,
            t.trials,
            if within.iter().all(|&w| w) {
                "yes"
            } else {
                "no"
            },
            100.0 * t.displacement_m,
            t.turned_deg
        );
    }
    md
}

/// The absolute part of the tracking target (forward m/s, sideways m/s, yaw
/// rad/s): within 20 % of the command or this. 2 cm/s is the issue's; 0.1 rad/s is
/// the choice for yaw (20 % of 0.5 rad/s).
pub const TRACKING_TOLERANCE: [f64; 3] = [0.02, 0.02, 0.1];

#[cfg(test)]
mod tests {
    use super::*;
    use gait_tasks::activity::{HELLO, SIT_DOWN};

    fn row(command: [f64; 3], mean: [f64; 3]) -> TrackingRow {
        TrackingRow {
            command,
            trials: 1,
            falls: 0,
            mean,
            spread: [0.0; 3],
            displacement_m: 0.0,
            turned_deg: 0.0,
        }
    }

    #[test]
    fn within_is_twenty_percent_or_the_absolute_tolerance() {
        let t = TRACKING_TOLERANCE;
        assert_eq!(row([0.25, 0.0, 0.0], [0.21, 0.0, 0.0]).within(t), [true; 3]);
        assert!(!row([0.25, 0.0, 0.0], [0.19, 0.0, 0.0]).within(t)[0]);
        // 20 % of 0.05 is 0.01: 2 cm/s applies.
        assert!(row([0.05, 0.0, 0.0], [0.031, 0.0, 0.0]).within(t)[0]);
        assert_eq!(
            row([0.0, 0.0, 1.0], [0.0, 0.03, 0.7]).within(t),
            [true, false, false]
        );
    }

    #[test]
    fn moves_are_the_six_that_walk_or_turn_their_way() {
        for (activity, [vx, vy, wz], _) in MOVES {
            // A turn's command turns the way its progress counts.
            let turned = gait_tasks::activity::Reading {
                turned_deg: wz.signum(),
                ..Default::default()
            };
            let goals = move_goal(activity).unwrap().goals();
            let progress = activity.kind().progress(&goals, &turned, 0.0).0;
            match (activity.turns(), activity.direction()) {
                (true, _) => assert!(vx == 0.0 && vy == 0.0 && progress > 0.0),
                (false, Some([x, y])) => {
                    assert!(wz == 0.0 && x * vx + y * vy > 0.0 && x * vy - y * vx == 0.0)
                }
                _ => panic!("{activity} neither walks nor turns"),
            }
            assert!(move_goal(activity).is_ok());
        }
        assert!(move_of(SIT_DOWN).is_none());
        let err = move_goal(HELLO).unwrap_err().to_string();
        assert!(
            err.contains("--activity") && err.contains("walk_backward"),
            "{err}"
        );
    }
}
