//! The walk by continuous control as a level: `NaoJointWalk-v2` learned by a box
//! learner (PPO by default) through the one level runner, its greedy checks a
//! nominal episode each, the fastest walk that covers the goal kept.
//!
//! The preset's `[joint_walk]` table holds all of it: the learner and its
//! budget, the rhythm of the checks, the goal, the environment's settings
//! (`[joint_walk.task]`) and the learners' tables (`[joint_walk.ppo]`,
//! `[joint_walk.cem]`). Presets without the table (the paper's) are unchanged.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use gait_env::{BoxSpace, Env, NoMask, TimeLimit};
use gait_learn::cem::CemConfig;
use gait_learn::ppo::PpoConfig;
use gait_learn::{LearnerConfig, LearnerKind, Policy};
use gait_robot::RobotModel;
use gait_sim::SimConfig;
use gait_tasks::joint_walk::Command;
use gait_tasks::{JointWalkConfig, JointWalkEnv, joint_walk_v2};
use serde::{Deserialize, Serialize};

use crate::runner::error::{Result, ResultExt, RunError};
use crate::runner::level::{Check, Keep, Learned, Level, LevelPlan, LevelRun, Purpose, run_level};
use crate::runner::preset::{LevelTable, Preset};
use crate::runner::progress::Progress;

/// The kept policy's file in a run directory.
pub const JOINT_WALKER_FILE: &str = "policy.safetensors";
/// The result file in a run directory.
pub const JOINT_WALK_RESULT: &str = "result.json";

/// The largest budget a run takes, environment steps (10^10: some 6 years of
/// simulated walking at 50 Hz).
pub const MAX_TOTAL_STEPS: u64 = 10_000_000_000;

/// The preset's `[joint_walk]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct JointWalkSettings {
    /// The learner (`ppo` or `cem`; box actions). Default `ppo`.
    pub learner: LearnerKind,
    /// The budget, environment (control) steps. Default 2 000 000.
    pub total_steps: u64,
    /// Environment steps between greedy checks. Default 100 000.
    pub check_every_steps: u64,
    /// A check is a success when the robot covers this far along its start
    /// heading without a fall, metres. Default 2 (the course of `eval`).
    pub goal_m: f64,
    /// Terrains the training episodes walk on, by name or file as `--terrain`
    /// takes them (`ramp-up-4`, `bumps-1cm`, ...), one drawn per episode (the
    /// task's `randomise.terrains`). Default empty: the `[sim]` terrain.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub train_terrains: Vec<String>,
    /// The environment.
    pub task: JointWalkConfig,
    /// The ZMP engine walk whose joint targets the `imitation` term pays the
    /// walk for following (`[joint_walk.teacher]`); none: no teacher.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub teacher: Option<crate::levels::teacher::TeacherSettings>,
    /// PPO's table (with `learner = "ppo"`).
    pub ppo: PpoConfig,
    /// The cross-entropy method's table (with `learner = "cem"`).
    pub cem: CemConfig,
    /// Begin from the policy of another `walk continuous` run (its directory or
    /// walker folder) instead of fresh networks, with PPO (a warm start,
    /// [`warm_start_from`]): the command walker learned from the walk straight
    /// on. Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub init_from: Option<std::path::PathBuf>,
}

impl Default for JointWalkSettings {
    fn default() -> Self {
        Self {
            learner: LearnerKind::Ppo,
            total_steps: 2_000_000,
            check_every_steps: 100_000,
            goal_m: 2.0,
            train_terrains: Vec::new(),
            task: JointWalkConfig::default(),
            teacher: None,
            ppo: PpoConfig::default(),
            cem: CemConfig::default(),
            init_from: None,
        }
    }
}

impl LevelTable for JointWalkSettings {
    const NAME: &'static str = "joint_walk";
    const OPTIONAL: bool = true;
    /// Its own fields ([`JointWalkSettings::validate`]) and its task against the
    /// preset's physics.
    fn check(&self, preset: &Preset) -> Result<()> {
        self.validate()?;
        self.task
            .validate(&preset.sim)
            .map_err(RunError::from)
            .context("[joint_walk.task]")
    }
}

impl JointWalkSettings {
    /// The learner with its table and the budget.
    pub fn learner_config(&self) -> Result<LearnerConfig> {
        let config = match self.learner {
            LearnerKind::Ppo => LearnerConfig::Ppo(self.ppo.clone()),
            LearnerKind::Cem => LearnerConfig::Cem(self.cem.clone()),
            LearnerKind::Dqn => {
                return Err(RunError::invalid(
                    "joint_walk.learner",
                    "dqn",
                    "learns discrete actions: the joint walk's are a box, learned by ppo or cem",
                ));
            }
        };
        Ok(config.with_total_steps(self.total_steps))
    }

    /// Checks the table's own fields (the task's and learners' are checked where
    /// they are built).
    pub fn validate(&self) -> Result<()> {
        self.learner_config()?.validate()?;
        if !(1..=MAX_TOTAL_STEPS).contains(&self.total_steps) {
            return Err(RunError::invalid(
                "joint_walk.total_steps",
                self.total_steps,
                format!("give 1 to {MAX_TOTAL_STEPS} environment steps"),
            ));
        }
        if self.check_every_steps == 0 {
            return Err(RunError::invalid(
                "joint_walk.check_every_steps",
                0,
                "must be at least 1",
            ));
        }
        if !(self.goal_m.is_finite() && self.goal_m > 0.0) {
            return Err(RunError::invalid(
                "joint_walk.goal_m",
                self.goal_m,
                "a distance above 0 m",
            ));
        }
        if self.task.feedforward && self.teacher.is_none() {
            return Err(RunError::invalid(
                "joint_walk.task.feedforward",
                true,
                "adds the actions to a teacher's targets: give a [joint_walk.teacher]",
            ));
        }
        self.terrains().map(|_| ())
    }

    /// The environment's settings as the walker learns them, for `robot` in `sim`:
    /// the table's checked, the teacher's cycle and the default posture fitted to
    /// it (they are part of the task, and kept with the walker), the training
    /// terrains read in. The environment of `gaitlab walk continuous` is
    /// `joint_walk_v2(robot, sim, this)`.
    pub fn resolved_task(&self, robot: &RobotModel, sim: &SimConfig) -> Result<JointWalkConfig> {
        self.validate()?;
        let mut task = self.task.clone();
        if let Some(teacher) = &self.teacher {
            let cycle = crate::levels::teacher::teacher_cycle(robot, teacher, task.control_dt_s)?;
            crate::levels::teacher::fit_posture(&mut task, &cycle, robot)?;
            task.reference = Some(cycle);
            task.command_reference =
                crate::levels::teacher::teacher_grid(robot, teacher, task.control_dt_s)?;
        }
        task.randomise.terrains.extend(self.terrains()?);
        task.validate(sim)?;
        Ok(task)
    }

    /// The training terrains, read.
    pub fn terrains(&self) -> Result<Vec<gait_sim::Terrain>> {
        (self.train_terrains.iter())
            .map(|t| crate::runner::data::load_terrain(t).context("joint_walk.train_terrains"))
            .collect()
    }
}

/// The warm start of a run of `task` for `robot` from the walker in `dir` (a
/// `walk continuous` run or its walker folder): its PPO checkpoint, and its
/// observation laid onto `task`'s component by component; the command's parts
/// are new components when the two commands differ (the walk straight on's
/// forward speed, a constant it learned to ignore, gives way to the command
/// walker's three parts), all else is the same. Refused, naming `dir`, when it
/// holds no PPO run, or the two walks move other joints, step at another rate,
/// scale their actions otherwise or observe otherwise.
pub fn warm_start_from(
    dir: &Path,
    robot: &RobotModel,
    task: &JointWalkConfig,
) -> Result<gait_learn::ppo::WarmStart> {
    let refuse = |why: String| RunError::argument("joint_walk.init_from", dir.display(), why);
    let walker = crate::levels::joint_walker::joint_walker_dir(dir).ok_or_else(|| {
        refuse("holds no joint_walker.json: not a `walk continuous` run".to_owned())
    })?;
    let checkpoint = walker.join(gait_learn::ppo::PPO_CHECKPOINT_FILE);
    if !checkpoint.is_file() {
        return Err(refuse(format!(
            "holds no {}: not a run learned by ppo",
            gait_learn::ppo::PPO_CHECKPOINT_FILE
        )));
    }
    let source = crate::levels::joint_walker::load_joint_walker(&walker, robot)?.config;
    let same = [
        ("control_dt_s", source.control_dt_s, task.control_dt_s),
        (
            "action_scale_rad",
            source.action_scale_rad,
            task.action_scale_rad,
        ),
        ("clock_hz", source.clock_hz(), task.clock_hz()),
    ];
    if let Some((field, a, b)) = same.iter().find(|(_, a, b)| a != b) {
        return Err(refuse(format!("its {field} is {a}, this run's {b}")));
    }
    let dim = |config| crate::levels::joint_walker::observation_dim(robot, config);
    let (n, m) = (dim(&source), dim(task));
    let (c_old, c_new) = (source.command_dims(), task.command_dims());
    // The layout ends [..., command (C), heading (1)].
    let body = n - c_old - 1;
    if m - c_new - 1 != body {
        return Err(refuse(format!(
            "it observes {n} components, this run {m}: they differ beyond the command"
        )));
    }
    let mut inputs: Vec<Option<usize>> = (0..body).map(Some).collect();
    if c_old == c_new {
        inputs.extend((body..body + c_new).map(Some));
    } else {
        inputs.extend(std::iter::repeat_n(None, c_new));
    }
    inputs.push(Some(n - 1));
    Ok(gait_learn::ppo::WarmStart {
        checkpoint: std::path::absolute(&checkpoint).unwrap_or(checkpoint),
        source_inputs: n,
        inputs: m,
        inputs_from: (inputs.iter().enumerate())
            .filter_map(|(to, from)| Some([to, (*from)?]))
            .collect(),
    })
}

/// The mirror image of `task`'s observations and actions for PPO's mirror loss
/// (`mirror_coef`), from `robot`'s `[mirror]`; refused, naming the field, for a
/// robot without one or a walk that is not its own mirror image.
pub fn mirror_maps(
    robot: &RobotModel,
    task: &JointWalkConfig,
    coef: f32,
) -> Result<gait_learn::ppo::MirrorMaps> {
    let legs = gait_tasks::joint_walk::LegLayout::new(robot, task);
    let refuse = |why: String| RunError::invalid("joint_walk.ppo.mirror_coef", coef, why);
    match gait_tasks::joint_walk::observation::mirror_image(robot, &legs, task.command_dims()) {
        Ok(Some(image)) => Ok(gait_learn::ppo::MirrorMaps {
            observation: image.observation,
            action: image.action,
        }),
        Ok(None) => Err(refuse(format!(
            "the robot {} has no [mirror] to mirror the walk by",
            robot.name
        ))),
        Err(why) => Err(refuse(why)),
    }
}

/// What a greedy check measured of its episode (ground truth).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JointWalkCheck {
    /// Distance along the start heading when the episode ended, metres.
    pub forward_m: f64,
    /// Simulated seconds of the episode.
    pub seconds: f64,
    /// Mean forward speed over the episode, m/s.
    pub speed_m_s: f64,
    /// Whether it ended in a fall.
    pub fell: bool,
    /// The episode's return (the sum of its reward terms).
    pub episode_return: f64,
    /// The command walker's: the mean over the episode's commands of how far
    /// the achieved velocity was from the command (see [`TrackingError`]);
    /// none for the walk straight on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracking_error: Option<f64>,
}

/// How far a command walker's achieved velocity is from its commands, over one
/// episode: for each command held, its first second left out (the walk changes
/// pace), the distance of the mean achieved (vx, vy, yaw rate) from the command,
/// each part over the reward's kernel width (0.1 m/s, 0.2 rad/s by default); the
/// mean over the commands.
#[derive(Debug, Clone, Default)]
pub struct TrackingError {
    current: Option<(Command, [f64; 3], u32, u32)>,
    errors: Vec<f64>,
    sigma: [f64; 3],
    settle_steps: u32,
}

impl TrackingError {
    /// Errors over kernel widths `sigma_m_s` and `sigma_rad_s`, each command's
    /// first `settle_steps` left out.
    pub fn new(sigma_m_s: f64, sigma_rad_s: f64, settle_steps: u32) -> Self {
        TrackingError {
            sigma: [sigma_m_s, sigma_m_s, sigma_rad_s],
            settle_steps,
            ..Default::default()
        }
    }

    /// Adds one step under `command` with the achieved `motion`.
    pub fn add(&mut self, command: Command, motion: &gait_tasks::joint_walk::reward::Motion) {
        if self.current.as_ref().is_some_and(|(c, ..)| *c != command) {
            self.close();
        }
        let (_, sum, seen, kept) = self.current.get_or_insert((command, [0.0; 3], 0, 0));
        *seen += 1;
        if *seen > self.settle_steps {
            *kept += 1;
            let achieved = [
                motion.forward_m_s,
                motion.lateral_m_s,
                motion.yaw_rate_rad_s,
            ];
            for (s, a) in sum.iter_mut().zip(achieved) {
                *s += a;
            }
        }
    }

    fn close(&mut self) {
        if let Some((command, sum, _, kept)) = self.current.take()
            && kept > 0
        {
            let n = f64::from(kept);
            let e2: f64 = (command.parts().iter().zip(sum).zip(self.sigma))
                .map(|((c, s), w)| ((s / n - c) / w).powi(2))
                .sum();
            self.errors.push(e2.sqrt());
        }
    }

    /// The mean error over the commands so far (none before a command was
    /// held past its first second).
    pub fn finish(mut self) -> Option<f64> {
        self.close();
        let n = self.errors.len();
        (n > 0).then(|| self.errors.iter().sum::<f64>() / n as f64)
    }
}

/// The result of a joint-walk run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointWalkResult {
    /// The kept check (the fastest that covered the goal), if any.
    pub kept: Option<JointWalkCheck>,
    /// The last check.
    pub last: JointWalkCheck,
    /// Environment steps until the first success.
    pub steps_to_first_success: Option<u64>,
    /// Environment steps of the run.
    pub steps: u64,
}

/// The joint walk as a [`Level`].
pub struct JointWalkLevel<'a> {
    /// The robot.
    pub robot: &'a RobotModel,
    /// The physics settings.
    pub sim: &'a SimConfig,
    /// The settings.
    pub settings: &'a JointWalkSettings,
}

impl Level for JointWalkLevel<'_> {
    type Env = TimeLimit<JointWalkEnv>;
    type Outcome = JointWalkCheck;
    type Result = JointWalkResult;

    fn seed_label(&self) -> &'static str {
        "joint-walk"
    }
    fn result_file(&self) -> &'static str {
        JOINT_WALK_RESULT
    }
    fn policy_file(&self) -> &'static str {
        JOINT_WALKER_FILE
    }
    fn keep(&self) -> Keep {
        Keep::Best
    }
    fn describe(&self) -> String {
        format!("joint walk ({} learner)", self.settings.learner.name())
    }
    fn make_env(&self, purpose: Purpose) -> Result<Self::Env> {
        let mut task = self.settings.task.clone();
        if purpose == Purpose::Check {
            // The checks run the nominal task: no randomised physics.
            task.randomise = Default::default();
        }
        Ok(joint_walk_v2(self.robot, self.sim.clone(), task)?)
    }
    fn check(
        &mut self,
        policy: &mut dyn Policy<BoxSpace>,
        env: &mut Self::Env,
        seed: u64,
    ) -> Result<Check<JointWalkCheck>> {
        let mut observation = env.reset(Some(seed))?;
        let mut episode_return = 0.0;
        let config = env.inner().config();
        let settle = (1.0 / config.control_dt_s).round() as u32;
        let mut tracking = TrackingError::new(
            config.rewards.velocity_sigma_m_s,
            config.rewards.turn_sigma_rad_s,
            settle,
        );
        let (forward_m, seconds, fell) = loop {
            let step = env.step(policy.act(&observation, &NoMask))?;
            episode_return += f64::from(step.reward.total());
            if let Some(command) = step.info.inner.command {
                tracking.add(command, &step.info.inner.motion);
            }
            if step.done() {
                let seconds =
                    f64::from(step.info.elapsed_steps) * env.inner().config().control_dt_s;
                break (step.info.inner.forward_m, seconds, step.terminated);
            }
            observation = step.observation;
        };
        let speed_m_s = forward_m / seconds.max(1e-9);
        let tracking_error = tracking.finish();
        let outcome = JointWalkCheck {
            forward_m,
            seconds,
            speed_m_s,
            fell,
            episode_return,
            tracking_error,
        };
        Ok(match tracking_error {
            // A command walker succeeds when it stays up through its commands;
            // the one that follows them best is kept.
            Some(error) => Check {
                success: !fell,
                rejected: false,
                score: error,
                outcome,
            },
            // The fastest success is kept.
            None => Check {
                success: !fell && forward_m >= self.settings.goal_m,
                rejected: false,
                score: -speed_m_s,
                outcome,
            },
        })
    }
    fn result(&self, learned: Learned<JointWalkCheck>) -> JointWalkResult {
        JointWalkResult {
            kept: learned.kept.map(|k| k.outcome),
            last: learned.last.outcome,
            steps_to_first_success: learned.steps_to_first_success,
            steps: learned.steps,
        }
    }
    fn gait(dir: &Path, robot: &RobotModel) -> Result<Box<dyn crate::eval::trials::Gait>> {
        Ok(Box::new(
            crate::levels::joint_walker::JointWalkerGait::load(dir, robot)?,
        ))
    }
}

/// The walker's folder inside a run directory.
pub const JOINT_WALKER_DIR: &str = "walker";

/// A `walk continuous` run: what to learn, and where.
pub struct JointWalkJob<'a> {
    /// The robot.
    pub robot: &'a RobotModel,
    /// The preset (its `[sim]` and `[joint_walk]` tables).
    pub preset: &'a crate::runner::preset::Preset,
    /// The preset's name, for the run's header.
    pub preset_name: &'a str,
    /// The settings (the preset's `[joint_walk]`, with any flags laid over).
    pub settings: &'a JointWalkSettings,
    /// The root seed.
    pub seed: u64,
    /// The run directory.
    pub out: &'a Path,
}

/// Learns the joint walk of a job into `out/walker/`, after checking every
/// setting and claiming `out` (locked; a stopped run resumes, a finished one is
/// read back, one of other settings refused).
pub fn learn_joint_walk(
    job: &JointWalkJob<'_>,
    stop: Option<&AtomicBool>,
    progress: &dyn Progress,
) -> Result<LevelRun<JointWalkResult>> {
    let sim = &job.preset.sim;
    let settings = &JointWalkSettings {
        task: job.settings.resolved_task(job.robot, sim)?,
        ..job.settings.clone()
    };
    let mut learner = settings.learner_config()?;
    if let Some(dir) = &settings.init_from {
        match &mut learner {
            LearnerConfig::Ppo(ppo) => {
                ppo.warm_start = Some(warm_start_from(dir, job.robot, &settings.task)?)
            }
            _ => {
                return Err(RunError::invalid(
                    "joint_walk.init_from",
                    dir.display(),
                    "a warm start is PPO's: set learner = \"ppo\"",
                ));
            }
        }
    }
    if let LearnerConfig::Ppo(ppo) = &mut learner
        && ppo.mirror_coef > 0.0
    {
        ppo.mirror = Some(mirror_maps(job.robot, &settings.task, ppo.mirror_coef)?);
    }
    let plan = LevelPlan {
        learner,
        check_every_steps: settings.check_every_steps,
        restart_every_steps: 0,
        seed: job.seed,
    };
    let mut extra = vec![format!("total_steps = {}", settings.total_steps)];
    if let Some(dir) = &settings.init_from {
        extra.push(format!("init_from = {:?}", dir.display().to_string()));
    }
    // The run records its table whole, as a resume reads it.
    let whole = job.preset.with_table_defaults::<JointWalkSettings>()?;
    let _lock = crate::runner::prologue::RunStart {
        out: job.out,
        kind: "joint-walk",
        robot: job.robot,
        preset: &whole,
        preset_name: job.preset_name,
        seed: job.seed,
        extra: &extra,
        tables: &["sim", "joint_walk"],
        poses: None,
    }
    .claim()?;
    let mut level = JointWalkLevel {
        robot: job.robot,
        sim,
        settings,
    };
    let walker = job.out.join(JOINT_WALKER_DIR);
    crate::levels::joint_walker::write_joint_walker_config(&walker, &settings.task)?;
    progress.stage("joint walk", settings.total_steps, "steps");
    run_level(&mut level, &plan, &walker, stop, progress)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_command_walk_reads_its_table_from_the_preset() {
        let (_, command) = Preset::load("command_walk").unwrap();
        let settings: JointWalkSettings = command.table_if().unwrap().unwrap();
        assert!(settings.task.commands.is_some());
        assert!(settings.task.feedforward);
        let grid = settings.teacher.as_ref().unwrap().command_grid.as_ref();
        assert_eq!(grid.map(|g| g.turn_rad_s.len()), Some(3));
        let (_, paper) = Preset::load("paper").unwrap();
        assert!(!paper.has_table::<JointWalkSettings>());
        assert_eq!(paper.table_if::<JointWalkSettings>().unwrap(), None);
    }

    #[test]
    fn the_mirror_loss_needs_a_robot_with_a_mirror() {
        let mut robot = crate::load_robot("nao").unwrap();
        let task = JointWalkConfig::default();
        let maps = mirror_maps(&robot, &task, 1.0).unwrap();
        assert_eq!(maps.action.len(), 11);
        maps.validate(maps.observation.len(), 11).unwrap();
        robot.mirror = None;
        let err = mirror_maps(&robot, &task, 1.0).unwrap_err().to_string();
        assert!(
            err.contains("joint_walk.ppo.mirror_coef") && err.contains("has no [mirror]"),
            "{err}"
        );
    }

    /// The feed-forward adds the actions to a teacher's targets: without a teacher
    /// the table is refused before anything runs; with the `joint_walk` preset's
    /// teacher and a command grid, the resolved task holds the grid it reads.
    #[test]
    fn the_feedforward_needs_a_teacher() {
        let (_, preset) = Preset::load("command_walk").unwrap();
        let mut settings: JointWalkSettings = preset.table_if().unwrap().unwrap();
        settings.task.feedforward = true;
        settings.validate().unwrap();
        let robot = crate::load_robot("nao").unwrap();
        settings.teacher.as_mut().unwrap().command_grid =
            Some(crate::levels::teacher::CommandGrid {
                forward_m_s: vec![0.0, 0.15],
                left_m_s: vec![0.0],
                turn_rad_s: vec![0.0],
            });
        let task = settings
            .resolved_task(&robot, &SimConfig::default())
            .unwrap();
        assert_eq!(task.command_reference.map(|g| g.cycles.len()), Some(2));
        settings.teacher = None;
        let err = settings.validate().unwrap_err().to_string();
        assert!(err.contains("joint_walk.task.feedforward"), "{err}");
    }
}
