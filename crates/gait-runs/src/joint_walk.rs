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
use gait_tasks::{JointWalkConfig, JointWalkEnv, joint_walk_v2};
use serde::{Deserialize, Serialize};

use crate::error::{Result, ResultExt, RunError};
use crate::level::{Check, Keep, Learned, Level, LevelPlan, LevelRun, Purpose, run_level};
use crate::progress::Progress;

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
    pub teacher: Option<crate::teacher::TeacherSettings>,
    /// PPO's table (with `learner = "ppo"`).
    pub ppo: PpoConfig,
    /// The cross-entropy method's table (with `learner = "cem"`).
    pub cem: CemConfig,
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
        }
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
        self.learner_config()?;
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
            let cycle = crate::teacher::teacher_cycle(robot, teacher, task.control_dt_s)?;
            crate::teacher::fit_posture(&mut task, &cycle, robot)?;
            task.reference = Some(cycle);
        }
        task.randomise.terrains.extend(self.terrains()?);
        task.validate(sim)?;
        Ok(task)
    }

    /// The training terrains, read.
    pub fn terrains(&self) -> Result<Vec<gait_sim::Terrain>> {
        (self.train_terrains.iter())
            .map(|t| crate::data::load_terrain(t).context("joint_walk.train_terrains"))
            .collect()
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
        let (forward_m, seconds, fell) = loop {
            let step = env.step(policy.act(&observation, &NoMask))?;
            episode_return += f64::from(step.reward.total());
            if step.done() {
                let seconds =
                    f64::from(step.info.elapsed_steps) * env.inner().config().control_dt_s;
                break (step.info.inner.forward_m, seconds, step.terminated);
            }
            observation = step.observation;
        };
        let speed_m_s = forward_m / seconds.max(1e-9);
        let outcome = JointWalkCheck {
            forward_m,
            seconds,
            speed_m_s,
            fell,
            episode_return,
        };
        Ok(Check {
            success: !fell && forward_m >= self.settings.goal_m,
            rejected: false,
            // The fastest success is kept.
            score: -speed_m_s,
            outcome,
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
    fn gait(dir: &Path, robot: &RobotModel) -> Result<Box<dyn crate::eval::Gait>> {
        Ok(Box::new(crate::joint_walker::JointWalkerGait::load(
            dir, robot,
        )?))
    }
}

/// The walker's folder inside a run directory.
pub const JOINT_WALKER_DIR: &str = "walker";

/// A `walk continuous` run: what to learn, and where.
pub struct JointWalkJob<'a> {
    /// The robot.
    pub robot: &'a RobotModel,
    /// The preset (its `[sim]` and `[joint_walk]` tables).
    pub preset: &'a crate::preset::Preset,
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
    let plan = LevelPlan {
        learner: settings.learner_config()?,
        check_every_steps: settings.check_every_steps,
        restart_every_steps: 0,
        seed: job.seed,
    };
    std::fs::create_dir_all(job.out).map_err(crate::error::io("creating", job.out))?;
    let extra = [format!("total_steps = {}", settings.total_steps)];
    let header =
        crate::rundir::run_header("joint-walk", job.robot, job.preset_name, job.seed, &extra);
    let _lock = crate::rundir::claim_run_dir(job.out, &header, job.preset, &["sim", "joint_walk"])?;
    let mut level = JointWalkLevel {
        robot: job.robot,
        sim,
        settings,
    };
    let walker = job.out.join(JOINT_WALKER_DIR);
    crate::joint_walker::write_joint_walker_config(&walker, &settings.task)?;
    progress.stage("joint walk", settings.total_steps, "steps");
    run_level(&mut level, &plan, &walker, stop, progress)
}
