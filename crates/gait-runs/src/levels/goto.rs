//! Level 3: `goto`, a task learned from activities (the paper's third level: "tasks"
//! as sequences of activities).
//!
//! A marker is placed at a random distance and bearing from where the robot stands,
//! with a heading to face. Each action of the level-3 Q-network runs one learned
//! activity (walk forward, walk backward, turn left or right, step sideways) for
//! [`GotoConfig::option_s`] seconds: the activity's walker reads the sensors and picks
//! its poses, as it learned to, from a heading it takes for its own start. An action
//! that changes the activity first holds its start posture (StandInit for the walks,
//! turns and side steps) for [`GotoConfig::settle_s`], so
//! that the next activity begins near where it learned to begin; so does an action
//! that goes on with an activity that has run [`GotoConfig::resettle_after_s`]. The state
//! is where the marker is relative to the robot by the robot's own account (odometry
//! of the feet and the inertial unit's yaw) and how far its heading is from the one
//! to face. The episode ends when the robot believes it stands within
//! [`GotoConfig::reach_m`] of the marker, facing within
//! [`GotoConfig::heading_tolerance_deg`] (each less a margin for the estimate's
//! error, [`GotoConfig::stop_margin_m`] and [`GotoConfig::stop_margin_deg`]), on a
//! fall, or at the time limit.
//!
//! Rewards: `goal` (+10), `fall` (-10), `time` (a small cost a second), and a
//! potential-based `progress` term (Ng, Harada and Russell 1999) that pays each
//! metre and radian the robot's estimate comes closer, so that a random marker
//! 0.5-2 m away is not a needle in a haystack.

use std::path::{Path, PathBuf};

use gait_env::Env;
use gait_learn::Policy;
use gait_learn::dqn::GreedyPolicy;
use gait_robot::RobotModel;
use gait_sim::{SimConfig, World};
use gait_tasks::{Activity, FallDetection};
use serde::{Deserialize, Serialize};

use crate::eval::replay::Replay;
use crate::eval::trials::Gait;
use crate::levels::activity::{WALKER_DIR, load_activity};
use crate::runner::error::{Result, ResultExt, RunError, io, parse};
use crate::runner::fall::FallChoice;
use crate::runner::level::{Check, Keep, Learned, Level, PhysicsSteps, Purpose};
use crate::runner::preset::{LevelTable, Preset};

pub use gait_tasks::goto::{GOTO_OBSERVATION_SIZE, GotoConfig, GotoEnv, GotoInfo, Marker};

impl LevelTable for GotoConfig {
    const NAME: &'static str = "goto";
    const OPTIONAL: bool = false;
    /// Its own fields ([`GotoConfig::validate`]) and its learner with its budget
    /// ([`goto_learner`]).
    fn check(&self, preset: &Preset) -> Result<()> {
        self.validate().map_err(RunError::from_field)?;
        goto_learner(self, preset)
            .validate()
            .with_context(|| format!("goto.total_steps = {}", self.total_steps))?;
        Ok(())
    }
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// The task's learner: the preset's `[walk_dqn]` with `goto.total_steps`.
pub fn goto_learner(config: &GotoConfig, preset: &Preset) -> gait_learn::LearnerConfig {
    preset.walk_learner().with_total_steps(config.total_steps)
}

/// The activity folder of `dir` for `activity`: `DIR/NAME`.
pub fn activity_dir(dir: &Path, activity: Activity) -> PathBuf {
    dir.join(activity.name())
}

/// Loads the walkers of `config`'s activities from the folders of `dir`; a missing
/// one is named. A `dir` that is a command walker's run gives its moves instead
/// ([`crate::levels::command_moves`]): one policy, each action holding a command.
pub fn load_walkers(
    dir: &Path,
    config: &GotoConfig,
    robot: &RobotModel,
) -> Result<Vec<Box<dyn gait_tasks::Walker>>> {
    use crate::levels::command_moves::{command_moves, is_command_walker};
    if is_command_walker(dir) {
        let moves = command_moves(dir, &config.activities, robot)?;
        return Ok(moves
            .into_iter()
            .map(|m| Box::new(m) as Box<dyn gait_tasks::Walker>)
            .collect());
    }
    config
        .activities
        .iter()
        .map(|&a| {
            let folder = activity_dir(dir, a);
            if !folder.join(WALKER_DIR).is_dir() {
                return Err(RunError::argument(
                    "--activities",
                    dir.display(),
                    format!(
                        "has no learned {a} in {} (`gaitlab activity learn {a} --out {}` writes it)",
                        folder.display(),
                        folder.display()
                    ),
                ));
            }
            let walker = load_activity(&folder, robot).with_context(|| format!("activity {a}"))?;
            Ok(Box::new(walker) as Box<dyn gait_tasks::Walker>)
        })
        .collect()
}

/// The SHA-256 of what a task of `config` acts with, from the activities in `dir`:
/// for each activity in action order, its name and the SHA-256 of each file its
/// walker is loaded from (the walker's run file and network, the run's poses), so
/// that a task resumed over an activity relearned or edited is refused by content.
pub fn activities_sha256(dir: &Path, config: &GotoConfig) -> Result<String> {
    use crate::levels::walk::{WALKER_FILE, WALKER_NET};
    use crate::runner::prologue::RUN_POSES_FILE;
    use crate::runner::rundir::sha256_hex;
    let mut listing = String::new();
    if let Some(walker) = crate::levels::joint_walker::joint_walker_dir(dir) {
        // A command walker's moves: its settings and its policy.
        use crate::levels::joint_walk::JOINT_WALKER_FILE;
        use crate::levels::joint_walker::JOINT_WALKER_CONFIG;
        for name in [JOINT_WALKER_CONFIG, JOINT_WALKER_FILE] {
            let file = walker.join(name);
            let bytes = std::fs::read(&file).map_err(io("reading", &file))?;
            listing.push_str(&format!("command walker {name} {}\n", sha256_hex(&bytes)));
        }
        return Ok(sha256_hex(listing.as_bytes()));
    }
    for &a in &config.activities {
        let folder = activity_dir(dir, a);
        let walker = folder.join(WALKER_DIR);
        for file in [
            walker.join(WALKER_FILE),
            walker.join(WALKER_NET),
            folder.join(RUN_POSES_FILE),
        ] {
            let hash = match std::fs::read(&file) {
                Ok(bytes) => sha256_hex(&bytes),
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => "-".to_owned(),
                Err(e) => return Err(io("reading", &file)(e)),
            };
            let name = file.file_name().map(|n| n.to_string_lossy().into_owned());
            listing.push_str(&format!("{a} {} {hash}\n", name.unwrap_or_default()));
        }
    }
    Ok(sha256_hex(listing.as_bytes()))
}

/// The task of `config` on a new world of `robot` and `sim`, acting with the
/// activities learned in `activities`, its episodes' starts perturbed by up to
/// `perturb_deg` a joint.
pub fn goto_env(
    robot: &RobotModel,
    sim: &SimConfig,
    config: &GotoConfig,
    activities: &Path,
    fall: FallDetection,
    perturb_deg: f64,
) -> Result<GotoEnv> {
    let walkers = load_walkers(activities, config, robot)?;
    let world = World::new(robot, sim.clone())?;
    GotoEnv::new(world, walkers, config.clone(), fall, perturb_deg).map_err(RunError::from_field)
}

/// What a greedy check of the task keeps: markers reached of those tried.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GotoCheck {
    /// Markers reached (by the robot's own account).
    pub reached: usize,
    /// Markers tried.
    pub tried: usize,
    /// Falls.
    pub falls: usize,
    /// Mean time of the reached ones, seconds.
    pub mean_time_s: Option<f64>,
}

/// What `task learn goto` writes to `task_run.json` beside the network.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TaskFile {
    /// The task's settings.
    pub config: GotoConfig,
    /// The folder of activities it acts with.
    pub activities_dir: PathBuf,
    /// The kept greedy check, if any reached a marker.
    pub kept: Option<GotoCheck>,
    /// Environment steps until a check first reached a marker.
    pub iterations_to_converge: Option<u64>,
    /// Environment steps of the run.
    pub steps: u64,
    /// Wall time of the run, seconds.
    pub wall_s: f64,
    /// Physics steps of the run.
    pub physics: PhysicsSteps,
}

/// The task file's name in its run directory.
pub const TASK_FILE: &str = "task_run.json";
/// The task's network.
pub const TASK_NET: &str = "task.safetensors";

/// `goto` as a [`Level`]: the policy that reaches the most of a check's markers kept.
pub struct GotoLevel<'a> {
    robot: &'a RobotModel,
    sim: &'a SimConfig,
    config: GotoConfig,
    activities: &'a Path,
    fall: &'a FallChoice,
}

impl<'a> GotoLevel<'a> {
    /// The `goto` of `config` in `preset`'s physics over the activities in
    /// `activities`.
    pub fn new(
        robot: &'a RobotModel,
        preset: &'a Preset,
        config: GotoConfig,
        activities: &'a Path,
        fall: &'a FallChoice,
    ) -> Self {
        GotoLevel {
            robot,
            sim: &preset.sim,
            config,
            activities,
            fall,
        }
    }
}

impl Level for GotoLevel<'_> {
    type Env = GotoEnv;
    type Outcome = GotoCheck;
    type Result = TaskFile;

    fn seed_label(&self) -> &'static str {
        "goto"
    }
    fn result_file(&self) -> &'static str {
        TASK_FILE
    }
    fn policy_file(&self) -> &'static str {
        TASK_NET
    }
    fn keep(&self) -> Keep {
        Keep::Best
    }
    fn describe(&self) -> String {
        "goto".into()
    }

    fn make_env(&self, purpose: Purpose) -> Result<GotoEnv> {
        let perturb = match purpose {
            Purpose::Train => self.config.train_start_perturbation_deg,
            Purpose::Check => 0.0,
        };
        goto_env(
            self.robot,
            self.sim,
            &self.config,
            self.activities,
            self.fall.detection(),
            perturb,
        )
    }

    fn check(
        &mut self,
        policy: &mut dyn Policy,
        env: &mut GotoEnv,
        seed: u64,
    ) -> Result<Check<GotoCheck>> {
        let tried = self.config.check_markers;
        let (mut reached, mut falls, mut times) = (0, 0, Vec::new());
        for k in 0..tried {
            let info = greedy_episode(
                policy,
                env,
                gait_learn::derive_seed_indexed(seed, "marker", k as u64),
                &mut |_, _| {},
            )?;
            falls += usize::from(info.fell);
            if info.reached {
                reached += 1;
                times.push(info.time_s);
            }
        }
        let mean_time_s =
            (!times.is_empty()).then(|| times.iter().sum::<f64>() / times.len() as f64);
        Ok(Check {
            success: reached > 0,
            rejected: false,
            // More markers first, then sooner.
            score: -(reached as f64) * 1e4 + mean_time_s.unwrap_or(0.0),
            outcome: GotoCheck {
                reached,
                tried,
                falls,
                mean_time_s,
            },
        })
    }

    fn result(&self, learned: Learned<GotoCheck>) -> TaskFile {
        TaskFile {
            config: self.config.clone(),
            activities_dir: self.activities.to_owned(),
            kept: learned.kept.map(|k| k.outcome),
            iterations_to_converge: learned.steps_to_first_success,
            steps: learned.steps,
            wall_s: learned.wall_s,
            physics: learned.physics,
        }
    }

    fn gait(_dir: &Path, _robot: &RobotModel) -> Result<Box<dyn Gait>> {
        Err(RunError::argument(
            "gait",
            "task:DIR",
            "a task is run by `gaitlab eval task:DIR` and `gaitlab view task:DIR`, which place its markers",
        ))
    }
}

/// One greedy episode of `policy` in `env` from `seed`; its last step's info and the
/// activities it ran.
pub fn greedy_episode(
    policy: &mut dyn Policy,
    env: &mut GotoEnv,
    seed: u64,
    on_frame: &mut dyn FnMut(&World, f64),
) -> Result<GotoInfo> {
    Ok(greedy_run(policy, env, seed, on_frame)?.0)
}

fn greedy_run(
    policy: &mut dyn Policy,
    env: &mut GotoEnv,
    seed: u64,
    on_frame: &mut dyn FnMut(&World, f64),
) -> Result<(GotoInfo, Vec<Activity>)> {
    let obs = env.reset(Some(seed))?;
    greedy_from(policy, env, obs, on_frame)
}

/// The rest of a greedy episode from its observation `obs` (the env just reset); its
/// last step's info and the activities it ran.
fn greedy_from(
    policy: &mut dyn Policy,
    env: &mut GotoEnv,
    mut obs: Vec<f32>,
    on_frame: &mut dyn FnMut(&World, f64),
) -> Result<(GotoInfo, Vec<Activity>)> {
    let mut ran = Vec::new();
    loop {
        let a = policy.act(&obs, &env.action_mask());
        let step = env.step_observed(a, on_frame)?;
        ran.push(step.info.activity);
        if step.done() {
            return Ok((step.info, ran));
        }
        obs = step.observation;
    }
}

/// A learned task, loaded: its settings, its policy, its walkers.
pub struct LearnedTask {
    /// What it was learned with.
    pub file: TaskFile,
    policy: GreedyPolicy,
    dir: PathBuf,
}

/// The sonars' wall a task run in `dir` learned with: its `config.toml`'s
/// `[sim] wall_distance_m`, metres (None if the file names none).
pub fn trained_wall_m(dir: &Path) -> Result<Option<f64>> {
    let file = dir.join("config.toml");
    let text = std::fs::read_to_string(&file).map_err(io("reading", &file))?;
    let invalid = |e| parse("invalid run configuration", &file)(e);
    let table: toml::Table = toml::from_str(&text).map_err(|e| invalid(e.to_string()))?;
    match table.get("sim").and_then(|s| s.get("wall_distance_m")) {
        None => Ok(None),
        Some(v) => v.as_float().map(Some).ok_or_else(|| {
            invalid(format!(
                "sim.wall_distance_m = {v} is not a number of metres"
            ))
        }),
    }
}

impl LearnedTask {
    /// Loads the task `task learn` wrote to `dir`.
    pub fn load(dir: &Path) -> Result<LearnedTask> {
        let file = dir.join(TASK_DIR).join(TASK_FILE);
        if !file.is_file() {
            return Err(RunError::argument(
                "gait",
                format!("\"task:{}\"", dir.display()),
                format!(
                    "{} holds no learned task (no {TASK_DIR}/{TASK_FILE}); `gaitlab task learn goto` writes one",
                    dir.display()
                ),
            ));
        }
        let text = std::fs::read_to_string(&file).map_err(io("reading", &file))?;
        let task: TaskFile =
            serde_json::from_str(&text).map_err(parse("invalid task file", &file))?;
        // Read back as its settings were checked when it was learned, and against its
        // network: a network acts once per activity, on the task's observation.
        let invalid = |message: String| parse("invalid task file", &file)(message);
        task.config
            .validate()
            .map_err(|e| invalid(format!("config: {}", RunError::from_field(e).chain())))?;
        let net_file = dir.join(TASK_DIR).join(TASK_NET);
        let policy = GreedyPolicy::load(&net_file, None)?;
        let net = policy.q_network().config();
        let activities = &task.config.activities;
        if net.outputs() != activities.len() {
            return Err(invalid(format!(
                "config.activities = {:?}: its network {} has {} outputs, one an activity, not {}",
                activities.iter().map(|a| a.name()).collect::<Vec<_>>(),
                net_file.display(),
                net.outputs(),
                activities.len(),
            )));
        }
        if net.inputs != GOTO_OBSERVATION_SIZE {
            return Err(invalid(format!(
                "its network {} takes {} inputs, not the {GOTO_OBSERVATION_SIZE} values the task observes",
                net_file.display(),
                net.inputs,
            )));
        }
        Ok(LearnedTask {
            file: task,
            policy,
            dir: dir.to_owned(),
        })
    }

    /// Its environment on `sim` for `robot`, its start perturbed by up to
    /// `perturb_deg` a joint.
    pub fn env(
        &self,
        robot: &RobotModel,
        sim: &SimConfig,
        fall: FallDetection,
        perturb_deg: f64,
    ) -> Result<GotoEnv> {
        let f = &self.file;
        goto_env(robot, sim, &f.config, &f.activities_dir, fall, perturb_deg)
    }
}

/// One trial of a task, by ground truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskTrial {
    /// Trial number, from 0.
    pub trial: usize,
    /// Its seed (marker, perturbation, noise).
    pub seed: u64,
    /// The marker, from the start's feet midpoint along the start's axes, metres.
    pub marker_m: [f64; 2],
    /// The heading to face, degrees from the start's.
    pub goal_heading_deg: f64,
    /// The robot stopped within the reach of the marker facing within the tolerance,
    /// by ground truth, without a fall.
    pub success: bool,
    /// The robot believed it had reached the marker.
    pub reached_by_estimate: bool,
    /// Whether it fell.
    pub fell: bool,
    /// The episode's simulated time, seconds.
    pub time_s: f64,
    /// The marker's distance at the end, by ground truth, metres.
    pub final_distance_m: f64,
    /// The heading error at the end, by ground truth, degrees.
    pub final_heading_error_deg: f64,
    /// The activities it ran, in order.
    pub activities: Vec<Activity>,
}

/// The trials of a task, summarised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskSummary {
    /// Trials.
    pub trials: usize,
    /// Successes by ground truth.
    pub successes: usize,
    /// Trials whose robot believed it had reached the marker.
    pub reached_by_estimate: usize,
    /// Falls.
    pub falls: usize,
    /// Mean time of the successes, seconds.
    pub mean_time_s: Option<f64>,
    /// Mean final distance over all trials, metres.
    pub mean_final_distance_m: f64,
    /// Mean absolute final heading error over all trials, degrees.
    pub mean_heading_error_deg: f64,
}

impl TaskSummary {
    /// The summary of a task's trials.
    pub fn of(rows: &[TaskTrial]) -> TaskSummary {
        let n = rows.len().max(1) as f64;
        let times: Vec<f64> = rows
            .iter()
            .filter(|r| r.success)
            .map(|r| r.time_s)
            .collect();
        TaskSummary {
            trials: rows.len(),
            successes: times.len(),
            reached_by_estimate: rows.iter().filter(|r| r.reached_by_estimate).count(),
            falls: rows.iter().filter(|r| r.fell).count(),
            mean_time_s: (!times.is_empty())
                .then(|| times.iter().sum::<f64>() / times.len() as f64),
            mean_final_distance_m: rows.iter().map(|r| r.final_distance_m).sum::<f64>() / n,
            mean_heading_error_deg: rows
                .iter()
                .map(|r| r.final_heading_error_deg.abs())
                .sum::<f64>()
                / n,
        }
    }
}

/// A task's whole evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskReport {
    /// The task's name (`task:DIR`).
    pub task: String,
    /// Start perturbation, degrees a joint.
    pub perturb_deg: f64,
    /// Root seed of the trials.
    pub seed: u64,
    /// One row a trial.
    pub rows: Vec<TaskTrial>,
    /// The summary.
    pub summary: TaskSummary,
}

/// Runs `trials` greedy episodes of the task in `dir` (trial k seeded
/// `derive_seed_indexed(seed, "task-trial", k)`), each from StandInit perturbed by up
/// to `perturb_deg`, on `sim` (its sensor noise included); trial 0 recorded as a
/// replay with its marker when `record` is set.
#[allow(clippy::too_many_arguments)]
pub fn evaluate_task(
    dir: &Path,
    robot: &RobotModel,
    sim: &SimConfig,
    fall: FallDetection,
    trials: usize,
    seed: u64,
    perturb_deg: f64,
    record: bool,
    progress: &mut dyn FnMut(&TaskTrial),
) -> Result<(TaskReport, Option<Replay>)> {
    if trials == 0 || trials > 10_000 {
        return Err(RunError::invalid(
            "trials",
            trials,
            "give 1 to 10000 trials",
        ));
    }
    let mut task = LearnedTask::load(dir)?;
    let mut env = task.env(robot, sim, fall, perturb_deg)?;
    let name = format!("task:{}", task.dir.display());
    let (reach, tolerance) = (
        task.file.config.reach_m,
        task.file.config.heading_tolerance_deg,
    );
    let mut rows = Vec::with_capacity(trials);
    let mut replay = None;
    for k in 0..trials {
        let trial_seed = gait_learn::derive_seed_indexed(seed, "task-trial", k as u64);
        let (info, ran) = if record && k == 0 {
            // The reset places the marker, which the replay draws.
            let obs = env.reset(Some(trial_seed))?;
            let mut r = Replay::new(&name, env.world());
            let (at, heading) = env.marker_world();
            r.set_marker(at, heading);
            let out = greedy_from(&mut task.policy, &mut env, obs, &mut |w, t| r.record(w, t))?;
            replay = Some(r);
            out
        } else {
            greedy_run(&mut task.policy, &mut env, trial_seed, &mut |_, _| {})?
        };
        let m = env.marker();
        let row = TaskTrial {
            trial: k,
            seed: trial_seed,
            marker_m: m.xy_m,
            goal_heading_deg: m.heading_rad.to_degrees(),
            success: !info.fell
                && info.truth_distance_m <= reach
                && info.truth_heading_error_deg.abs() <= tolerance,
            reached_by_estimate: info.reached,
            fell: info.fell,
            time_s: info.time_s,
            final_distance_m: info.truth_distance_m,
            final_heading_error_deg: info.truth_heading_error_deg,
            activities: ran,
        };
        if let Some(r) = replay.as_mut().filter(|_| k == 0) {
            r.summary = format!(
                "marker {:.2} m away: {} in {:.1} s, {:.1} cm from it, facing {:.0}° off{}",
                m.xy_m[0].hypot(m.xy_m[1]),
                if row.success {
                    "reached"
                } else {
                    "not reached"
                },
                row.time_s,
                100.0 * row.final_distance_m,
                row.final_heading_error_deg.abs(),
                if row.fell { ", fell" } else { "" }
            );
        }
        progress(&row);
        rows.push(row);
    }
    let summary = TaskSummary::of(&rows);
    Ok((
        TaskReport {
            task: name,
            perturb_deg,
            seed,
            rows,
            summary,
        },
        replay,
    ))
}

/// Where a task run keeps its learner (network, checkpoints, metrics), inside the run
/// directory.
pub const TASK_DIR: &str = "task";

/// The preset tables a task run reads.
pub const TASK_TABLES: &[&str] = &["sim", "fall", "walk_dqn", "goto"];

/// A `task learn goto` run.
pub struct TaskJob<'a> {
    /// The robot.
    pub robot: &'a RobotModel,
    /// The settings (`[goto]`; the learner is `[walk_dqn]` with `goto.total_steps`).
    pub preset: &'a Preset,
    /// The preset's name.
    pub preset_name: &'a str,
    /// The folder of learned activities, one subfolder each (`turn_left/`, ...).
    pub activities: &'a Path,
    /// Root seed.
    pub seed: u64,
    /// The run directory.
    pub out: &'a Path,
    /// A trained fall module given by the user, in place of building one.
    pub fall_module: Option<crate::runner::fall::FallModule>,
    /// Trials after learning (markers drawn from the trials' seeds, the start
    /// perturbed by up to 2° a joint).
    pub trials: usize,
    /// Set by Ctrl-C.
    pub stop: Option<&'a std::sync::atomic::AtomicBool>,
}

/// What `task learn goto` writes to `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskRunSummary {
    /// The preset's name.
    pub preset: String,
    /// Root seed.
    pub seed: u64,
    /// The activities' folder.
    pub activities: String,
    /// The actions, in order.
    pub actions: Vec<Activity>,
    /// How long an action runs its activity, seconds.
    pub option_s: f64,
    /// How long an action that changes the activity first holds StandInit, seconds
    /// ([`GotoConfig::settle_s`]; absent, 0, in a summary written before the hold).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub settle_s: f64,
    /// How long an activity runs before it holds StandInit again when the task goes on
    /// choosing it, seconds ([`GotoConfig::resettle_after_s`]; absent, 0: never).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub resettle_after_s: f64,
    /// Markers the kept check reached, of those it tried.
    pub kept_reached: Option<[usize; 2]>,
    /// Environment steps until a check first reached a marker.
    pub iterations_to_converge: Option<u64>,
    /// Environment steps of the run.
    pub env_steps: u64,
    /// Wall time of this invocation, trials included, seconds.
    pub wall_seconds: f64,
    /// The trials' summary.
    pub trials: TaskSummary,
}

/// Runs `task learn goto`: claims the directory, learns (or resumes, or reads back),
/// runs the trials (trial 0 as a replay with its marker) and writes the summary.
pub fn run_task(
    job: TaskJob<'_>,
    progress: &dyn crate::runner::progress::Progress,
) -> Result<(TaskRunSummary, TaskReport)> {
    let (robot, preset, out) = (job.robot, job.preset, job.out);
    let goto: GotoConfig = preset.table()?;
    preset.validate_learners()?;
    if job.trials == 0 || job.trials > 10_000 {
        return Err(RunError::argument(
            "--trials",
            job.trials,
            "give 1 to 10000 trials",
        ));
    }
    // The activities are loaded before anything is written: a missing one is named.
    load_walkers(job.activities, &goto, robot)?;
    // The run records its table whole, as a resume reads it.
    let whole = preset.with_table_defaults::<GotoConfig>()?;
    let (_lock, fall) = crate::runner::prologue::RunStart {
        out,
        kind: "task",
        robot,
        preset: &whole,
        preset_name: job.preset_name,
        seed: job.seed,
        extra: &[
            "learns = \"goto\"".to_owned(),
            format!("activities = {:?}", job.activities.display().to_string()),
            // By content: `activities` is then where they were read from, not
            // compared (`rundir::RunInput`'s two lines).
            format!(
                "activities_sha256 = {:?}",
                activities_sha256(job.activities, &goto)?
            ),
        ],
        tables: TASK_TABLES,
        poses: None,
    }
    .claim_with_fall(job.fall_module.clone(), progress)?;
    let start = std::time::Instant::now();
    let learner = goto_learner(&goto, preset);
    progress.stage("goto", learner.total_steps(), "steps");
    let check_every_steps = goto.eval_every_steps;
    let mut level = GotoLevel::new(robot, preset, goto, job.activities, &fall);
    let plan = crate::runner::level::LevelPlan {
        learner,
        check_every_steps,
        restart_every_steps: 0,
        seed: gait_learn::derive_seed_indexed(job.seed, "goto", 0),
    };
    let task_dir = out.join(TASK_DIR);
    let file = crate::runner::level::run_level(&mut level, &plan, &task_dir, job.stop, progress)?
        .into_result();
    progress.finish();
    progress.stage("trials", job.trials as u64, "trials");
    let (report, replay) = evaluate_task(
        out,
        robot,
        &preset.sim,
        // Trials are judged by ground truth, as every gait's.
        FallDetection::GroundTruth,
        job.trials,
        job.seed,
        2.0,
        true,
        &mut |_| progress.inc(1),
    )?;
    progress.finish();
    crate::runner::rundir::write_json(&out.join("trials.json"), &report)?;
    if let Some(r) = replay {
        crate::runner::rundir::write_atomic(
            &out.join(crate::levels::walk_run::REPLAY_FILE),
            r.to_html().as_bytes(),
        )?;
    }
    let summary = TaskRunSummary {
        preset: job.preset_name.to_owned(),
        seed: job.seed,
        activities: job.activities.display().to_string(),
        actions: file.config.activities.clone(),
        option_s: file.config.option_s,
        settle_s: file.config.settle_s,
        resettle_after_s: file.config.resettle_after_s,
        kept_reached: file.kept.as_ref().map(|k| [k.reached, k.tried]),
        iterations_to_converge: file.iterations_to_converge,
        env_steps: file.steps,
        wall_seconds: start.elapsed().as_secs_f64(),
        trials: report.summary.clone(),
    };
    crate::runner::rundir::write_json(&out.join(crate::runner::rundir::SUMMARY_FILE), &summary)?;
    Ok((summary, report))
}

#[cfg(test)]
mod tests {
    use super::*;
    use gait_tasks::activity::{TURN_LEFT, WALK_FORWARD};

    #[test]
    fn the_level_reads_its_table_from_the_preset() {
        let (_, gait) = Preset::load("gait").unwrap();
        let goto: GotoConfig = gait.table().unwrap();
        assert_eq!(goto.odometry, gait_sim::StancePoint::Pressure);
        assert_eq!(goto.settle_s, 0.8);
        assert_eq!(goto.resettle_after_s, 2.4);
        let paper: GotoConfig = Preset::load("paper").unwrap().1.table().unwrap();
        assert_eq!((paper.settle_s, paper.resettle_after_s), (0.0, 0.0));
        // A typo or a bad value is named with its table.
        let typo = Preset::parse(
            "[goto]
option_ss = 1.0
",
        )
        .unwrap();
        let err = typo.table::<GotoConfig>().unwrap_err().chain().to_string();
        assert!(err.contains("option_ss") && err.contains("[goto]"), "{err}");
        let bad = Preset::parse(
            "[goto]
option_s = 0.0
",
        )
        .unwrap();
        let err = bad.table::<GotoConfig>().unwrap_err().to_string();
        assert!(err.contains("goto.option_s"), "{err}");
        let budget = Preset::parse(
            "[goto]
total_steps = 0
",
        )
        .unwrap();
        let err = budget
            .table::<GotoConfig>()
            .unwrap_err()
            .chain()
            .to_string();
        assert!(err.contains("goto.total_steps"), "{err}");
        // A preset read from a file names the file.
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("bad.toml");
        std::fs::write(&file, "[goto]\noption_s = 0.0\n").unwrap();
        let (_, from_file) = Preset::load(file.to_str().unwrap()).unwrap();
        let err = from_file
            .table::<GotoConfig>()
            .unwrap_err()
            .chain()
            .to_string();
        assert!(
            err.contains("bad.toml") && err.contains("goto.option_s"),
            "{err}"
        );
    }

    #[test]
    fn a_task_run_records_its_table_whole_and_resumes_only_on_the_same_values() {
        use crate::runner::rundir::claim_run_dir;
        let dir = tempfile::tempdir().unwrap();
        let whole = |text: &str| {
            Preset::parse(text)
                .unwrap()
                .with_table_defaults::<GotoConfig>()
                .unwrap()
        };
        let first = whole("");
        assert!(first.to_toml().contains("[goto]"), "{}", first.to_toml());
        drop(claim_run_dir(dir.path(), "", &first, TASK_TABLES).unwrap());
        // The same values, one of them written out, resume.
        let option_s = GotoConfig::default().option_s;
        let same = whole(&format!("[goto]\noption_s = {option_s:?}\n"));
        drop(claim_run_dir(dir.path(), "", &same, TASK_TABLES).unwrap());
        // Another value does not.
        let other = whole("[goto]\noption_s = 2.0\n");
        let err = claim_run_dir(dir.path(), "", &other, TASK_TABLES).unwrap_err();
        assert!(err.to_string().contains("option_s"), "{err}");
    }

    #[test]
    fn a_task_runs_trials_by_the_wall_it_learned_with() {
        let dir = std::env::temp_dir().join(format!("gaitlab-unit-{}-wall", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let config = dir.join("config.toml");
        std::fs::write(
            &config,
            "# a task run\nseed = 0\n[sim]\nwall_distance_m = 3.0\n",
        )
        .unwrap();
        assert_eq!(trained_wall_m(&dir).unwrap(), Some(3.0));
        std::fs::write(&config, "seed = 0\n").unwrap();
        assert_eq!(trained_wall_m(&dir).unwrap(), None);
        std::fs::write(&config, "[sim]\nwall_distance_m = \"far\"\n").unwrap();
        let err = trained_wall_m(&dir).unwrap_err().to_string();
        assert!(
            err.contains("config.toml") && err.contains("wall_distance_m"),
            "{err}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_task_file_whose_activities_are_cut_to_one_is_refused_at_load() {
        use gait_learn::nn::{Activation, Init, Mlp, MlpConfig};
        use rand::SeedableRng;
        let root = tempfile::tempdir().unwrap();
        let task_dir = root.path().join(TASK_DIR);
        std::fs::create_dir_all(&task_dir).unwrap();
        // A network of the six moves, as `task learn goto` saves it.
        let net = MlpConfig::new(
            GOTO_OBSERVATION_SIZE,
            &[(8, Activation::Tanh), (6, Activation::Linear)],
            Init::TorchDefault,
        );
        let mlp = Mlp::new(net, &mut rand_chacha::ChaCha8Rng::seed_from_u64(0)).unwrap();
        GreedyPolicy::new(mlp)
            .save(&task_dir.join(TASK_NET))
            .unwrap();
        let task = |activities: Vec<Activity>| TaskFile {
            config: GotoConfig {
                activities,
                ..GotoConfig::default()
            },
            activities_dir: root.path().join("acts"),
            kept: None,
            iterations_to_converge: None,
            steps: 0,
            wall_s: 0.0,
            physics: PhysicsSteps::default(),
        };
        let file = task_dir.join(TASK_FILE);
        crate::runner::rundir::write_json(&file, &task(Activity::moves())).unwrap();
        assert!(LearnedTask::load(root.path()).is_ok());
        crate::runner::rundir::write_json(&file, &task(vec![WALK_FORWARD])).unwrap();
        let err = LearnedTask::load(root.path()).err().unwrap().to_string();
        assert!(
            err.contains("invalid task file")
                && err.contains(TASK_FILE)
                && err.contains("config.activities = [\"walk_forward\"]")
                && err.contains("6 outputs"),
            "{err}"
        );
        crate::runner::rundir::write_json(
            &file,
            &TaskFile {
                config: GotoConfig {
                    option_s: 1e9,
                    ..GotoConfig::default()
                },
                ..task(Activity::moves())
            },
        )
        .unwrap();
        let err = LearnedTask::load(root.path()).err().unwrap().to_string();
        assert!(
            err.contains(TASK_FILE) && err.contains("goto.option_s") && err.contains("1000000000"),
            "{err}"
        );
    }

    #[test]
    fn a_hold_between_activities_is_refused_outside_its_range() {
        for bad in [-0.1, 5.5, f64::NAN] {
            let c = GotoConfig {
                settle_s: bad,
                ..GotoConfig::default()
            };
            let err = c.validate().unwrap_err().to_string();
            assert!(err.contains("goto.settle_s"), "{err}");
        }
        for good in [0.0, 0.4, 5.0] {
            let c = GotoConfig {
                settle_s: good,
                ..GotoConfig::default()
            };
            c.validate().unwrap();
        }
        let held = |settle_s, resettle_after_s| GotoConfig {
            settle_s,
            resettle_after_s,
            ..GotoConfig::default()
        };
        for bad in [-1.0, 61.0, f64::NAN] {
            let err = held(0.8, bad).validate().unwrap_err().to_string();
            assert!(err.contains("goto.resettle_after_s"), "{err}");
        }
        let err = held(0.0, 1.2).validate().unwrap_err().to_string();
        assert!(
            err.contains("goto.resettle_after_s = 1.2") && err.contains("goto.settle_s"),
            "{err}"
        );
        held(0.8, 1.2).validate().unwrap();
        held(0.0, 0.0).validate().unwrap();
    }

    #[test]
    fn markers_are_drawn_in_range_and_by_seed() {
        let c = GotoConfig::default();
        let mut bearings = Vec::new();
        for seed in 0..200 {
            let m = Marker::draw(&c, seed);
            let d = m.xy_m[0].hypot(m.xy_m[1]);
            assert!((0.5 - 1e-12..=2.0 + 1e-12).contains(&d), "{d}");
            assert!(m.heading_rad.abs() <= std::f64::consts::PI + 1e-12);
            assert_eq!(m, Marker::draw(&c, seed));
            bearings.push(m.xy_m[1].atan2(m.xy_m[0]));
        }
        // Markers come from every side.
        assert!(bearings.iter().any(|&b| b > 2.5) && bearings.iter().any(|&b| b < -2.5));
        assert!(bearings.iter().any(|&b| b.abs() < 0.5));
        // A range of one value is that value.
        let fixed = GotoConfig {
            marker_distance_m: [1.0, 1.0],
            marker_bearing_deg: [90.0, 90.0],
            goal_heading_deg: [0.0, 0.0],
            ..GotoConfig::default()
        };
        let m = Marker::draw(&fixed, 7);
        assert!(m.xy_m[0].abs() < 1e-12 && (m.xy_m[1] - 1.0).abs() < 1e-12 && m.heading_rad == 0.0);
    }

    #[test]
    fn settings_are_checked_by_name() {
        let err = |c: GotoConfig| c.validate().unwrap_err().to_string();
        assert!(GotoConfig::default().validate().is_ok());
        let e = err(GotoConfig {
            activities: vec![TURN_LEFT, TURN_LEFT],
            ..GotoConfig::default()
        });
        assert!(
            e.contains("goto.activities") && e.contains("turn_left") && e.contains("twice"),
            "{e}"
        );
        let e = err(GotoConfig {
            marker_distance_m: [2.0, 1.0],
            ..GotoConfig::default()
        });
        assert!(
            e.contains("goto.marker_distance_m") && e.contains("[2.0, 1.0]"),
            "{e}"
        );
        let e = err(GotoConfig {
            max_episode_s: 0.5,
            ..GotoConfig::default()
        });
        assert!(e.contains("goto.max_episode_s = 0.5"), "{e}");
        let e = err(GotoConfig {
            goal_heading_deg: [-200.0, 0.0],
            ..GotoConfig::default()
        });
        assert!(e.contains("goto.goal_heading_deg"), "{e}");
        let e = err(GotoConfig {
            stop_margin_m: 0.1,
            ..GotoConfig::default()
        });
        assert!(
            e.contains("goto.stop_margin_m = 0.1") && e.contains("reach_m"),
            "{e}"
        );
        let e = err(GotoConfig {
            stop_margin_deg: -1.0,
            ..GotoConfig::default()
        });
        assert!(e.contains("goto.stop_margin_deg = -1"), "{e}");
    }
}
