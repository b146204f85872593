//! Level 2: walking as a [`Level`] over the poses of a library, one walker per action
//! time, its trials (the paper's 10 of 5 s and a harder, perturbed test), and the
//! learned walker as a [`Gait`].

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use anyhow::{Context, Result, bail};
use gait_env::{ActionMask, Env};
use gait_learn::Policy;
use gait_learn::dqn::{DqnConfig, GreedyPolicy};
use gait_learn::nn::Network;
use gait_robot::{Joints, RobotModel};
use gait_sim::{SensorNoise, Sensors, SimConfig, World};
use gait_tasks::{PoseLibrary, WalkEnv, WalkTaskConfig, walk_observation};
use serde::{Deserialize, Serialize};

use crate::eval::Gait;
use crate::fall::FallChoice;
use crate::level::{Check, Keep, Learned, Level, LevelPlan, LevelRun, Purpose, run_level};

pub use crate::walk_run::{
    REPLAY_FILE, ROBUST_NOISE, WalkJob, WalkRun, WalkSummary, WalkerEvals, WalkerRow,
    check_action_times, is_walker_dir, paper_trials, robust_trials, run_walk, walk_library,
    walker_dirs,
};

/// How level 2 is run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WalkLearning {
    /// The learning algorithm. Default `dqn` (configured by `[walk_dqn]`).
    pub learner: gait_learn::LearnerKind,
    /// The action times of the sweep, seconds. Paper: 0.10, 0.15, 0.20, 0.25.
    pub action_times_s: Vec<f64>,
    /// Environment steps between greedy checks (steps). Default 100.
    pub eval_every_steps: u64,
    /// Also offer the poses level 1 did not find (`found = false` in the library: the
    /// configuration a pose run ended in) as actions. Default false: level 2 acts on
    /// learned poses only.
    pub use_unfound_poses: bool,
    /// The discount of the `progress` shaping (`walk.progress_per_cm`). None (the
    /// default): the learner's `walk_dqn.gamma`, which makes it potential-based. 1: the
    /// undiscounted difference, which also pays the learner about (1 - γ) Φ a step for
    /// standing ahead (see `gait_tasks::WalkTaskConfig::progress_discount`).
    pub progress_discount: Option<f32>,
    /// Training episodes (not the greedy checks, not the trials) start from StandInit
    /// plus a random offset of up to this many degrees on every joint (domain
    /// randomisation, beyond the paper). Default 0.
    pub train_start_perturbation_deg: f64,
    /// Sensor noise of the training episodes, in place of `[sim] noise` (not of the
    /// greedy checks or the trials; beyond the paper). None (the default): the
    /// simulation's, off in both presets.
    pub train_noise: Option<SensorNoise>,
}

impl Default for WalkLearning {
    fn default() -> Self {
        WalkLearning {
            learner: gait_learn::LearnerKind::Dqn,
            action_times_s: vec![0.10, 0.15, 0.20, 0.25],
            eval_every_steps: 100,
            use_unfound_poses: false,
            progress_discount: None,
            train_start_perturbation_deg: 0.0,
            train_noise: None,
        }
    }
}

/// The level-2 DQN of the paper: figure 15 with the 11-150(tanh)-120(tanh)-12(ReLU) net.
pub fn paper_walk_dqn() -> DqnConfig {
    let mut c = DqnConfig::paper();
    c.q_network.hidden_units = vec![150, 120];
    c.q_network.output_activation = gait_learn::nn::Activation::Relu;
    c.total_steps = 4000;
    // Exploration ends halfway through the shorter level-2 run.
    c.epsilon.decay_steps = 2000;
    c
}

/// What one walker run found.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WalkerResult {
    /// Action time, seconds.
    pub action_time_s: f64,
    /// Whether a greedy episode ever covered the distance.
    pub reached: bool,
    /// Environment steps until a greedy episode first covered it (the paper's
    /// iterations to converge), if it did.
    pub iterations_to_converge: Option<u64>,
    /// Environment steps of the run.
    pub steps: u64,
    /// The fastest greedy episode: pose ids in order.
    pub poses_used: Vec<u8>,
    /// Its time to cover the distance by the sonars, seconds.
    pub time_to_goal_s: Option<f64>,
    /// Its ground-truth distance when the sonars said "covered", metres.
    pub truth_distance_m: Option<f64>,
    /// Wall time of the run, seconds.
    pub wall_s: f64,
}

impl WalkerResult {
    /// Speed over the goal distance, cm/s.
    pub fn speed_cm_s(&self, goal_m: f64) -> Option<f64> {
        self.time_to_goal_s.map(|t| 100.0 * goal_m / t)
    }
}

/// A greedy walk episode's outcome.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WalkEpisode {
    /// The actions (indices into the library), in order.
    pub actions: Vec<usize>,
    /// When the sonars said the goal was covered (or the episode's end), seconds.
    pub time_s: f64,
    /// The ground-truth distance then, metres.
    pub truth_distance_m: f64,
}

/// The walker's files inside its run directory.
pub const WALKER_NET: &str = "walker.safetensors";
/// The walker's description (action time, task, library).
pub const WALKER_FILE: &str = "walker_run.json";

/// The walker description saved beside its network.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WalkerFile {
    /// The task it was trained on (action time included).
    pub task: WalkTaskConfig,
    /// The pose library it acts with.
    pub library: PoseLibrary,
    /// The run's result.
    pub result: WalkerResult,
    /// The distance of the wall the sonars saw in training, metres (absent in walkers
    /// saved before it was recorded).
    #[serde(default)]
    pub wall_distance_m: Option<f64>,
}

/// Walking at one action time as a [`Level`]: cover the goal distance by the sonars
/// (`WalkEnv`), the fastest greedy episode kept.
pub struct WalkLevel<'a> {
    robot: &'a RobotModel,
    sim: &'a SimConfig,
    library: &'a PoseLibrary,
    learning: &'a WalkLearning,
    fall: &'a FallChoice,
    task: WalkTaskConfig,
}

impl<'a> WalkLevel<'a> {
    /// The walk of `job` at `action_time_s`.
    pub fn new(job: &WalkJob<'a>, fall: &'a FallChoice, action_time_s: f64) -> Self {
        let task = WalkTaskConfig {
            action_time_s,
            progress_discount: job
                .preset
                .walk_learning
                .progress_discount
                .unwrap_or(job.preset.walk_dqn.gamma),
            ..job.preset.walk.clone()
        };
        WalkLevel {
            robot: job.robot,
            sim: &job.preset.sim,
            library: job.library,
            learning: &job.preset.walk_learning,
            fall,
            task,
        }
    }
}

impl Level for WalkLevel<'_> {
    type Env = WalkEnv;
    type Outcome = WalkEpisode;
    type Result = WalkerFile;

    fn seed_label(&self) -> &'static str {
        "walk"
    }
    fn result_file(&self) -> &'static str {
        WALKER_FILE
    }
    fn policy_file(&self) -> &'static str {
        WALKER_NET
    }
    fn keep(&self) -> Keep {
        Keep::Best
    }
    fn describe(&self) -> String {
        format!("walker, action time {} s,", self.task.action_time_s)
    }

    fn make_env(&self, purpose: Purpose) -> Result<WalkEnv> {
        // Training episodes may be randomised; the greedy checks run the nominal task.
        let (sim, task) = match purpose {
            Purpose::Train => (
                SimConfig {
                    noise: self.learning.train_noise.unwrap_or(self.sim.noise),
                    ..self.sim.clone()
                },
                WalkTaskConfig {
                    start_perturbation_deg: self.learning.train_start_perturbation_deg,
                    ..self.task.clone()
                },
            ),
            Purpose::Check => (self.sim.clone(), self.task.clone()),
        };
        let world = World::new(self.robot, sim)?;
        Ok(WalkEnv::new(
            world,
            self.library,
            task,
            self.fall.detection(),
        )?)
    }

    fn check(
        &mut self,
        policy: &mut dyn Policy,
        env: &mut WalkEnv,
        seed: u64,
    ) -> Result<Check<WalkEpisode>> {
        let mut obs = env.reset(Some(seed))?;
        let mut actions = Vec::new();
        loop {
            let a = policy.act(&obs, &env.action_mask());
            actions.push(a);
            let step = env.step(a)?;
            if step.done() {
                let time_s = step.info.covered_at_s.unwrap_or(step.info.sim_time_s);
                return Ok(Check {
                    success: step.reward.term("goal").is_some_and(|g| g > 0.0),
                    rejected: false,
                    score: time_s,
                    outcome: WalkEpisode {
                        actions,
                        time_s,
                        truth_distance_m: step.info.truth_distance_m,
                    },
                });
            }
            obs = step.observation;
        }
    }

    fn result(&self, learned: Learned<WalkEpisode>) -> WalkerFile {
        let kept = learned.kept.as_ref().map(|k| &k.outcome);
        let result = WalkerResult {
            action_time_s: self.task.action_time_s,
            reached: kept.is_some(),
            iterations_to_converge: learned.steps_to_first_success,
            steps: learned.steps,
            poses_used: kept.map_or_else(Vec::new, |g| {
                g.actions.iter().map(|&a| self.library.pose[a].id).collect()
            }),
            time_to_goal_s: kept.map(|g| g.time_s),
            truth_distance_m: kept.map(|g| g.truth_distance_m),
            wall_s: learned.wall_s,
        };
        WalkerFile {
            task: self.task.clone(),
            library: self.library.clone(),
            result,
            wall_distance_m: Some(self.sim.wall_distance_m),
        }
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
    progress: &dyn crate::progress::Progress,
) -> Result<LevelRun<WalkerFile>> {
    let mut level = WalkLevel::new(job, fall, action_time_s);
    let plan = LevelPlan {
        learner: job.preset.walk_learning.learner,
        config: &job.preset.walk_dqn,
        check_every_steps: job.preset.walk_learning.eval_every_steps,
        restart_every_steps: 0,
        seed,
    };
    run_level(&mut level, &plan, dir, stop, progress)
}

/// A learned walker as a gait: every action time it reads the sensors, picks a pose
/// greedily and sends it to the servos.
pub struct WalkerGait {
    name: String,
    policy: GreedyPolicy,
    poses: Vec<Joints<f64>>,
    task: WalkTaskConfig,
    wall_distance_m: Option<f64>,
}

impl WalkerGait {
    /// Loads a walker directory written by [`learn_walker`].
    pub fn load(dir: &Path) -> Result<WalkerGait> {
        let file = dir.join(WALKER_FILE);
        let w: WalkerFile = serde_json::from_str(
            &std::fs::read_to_string(&file)
                .with_context(|| format!("reading walker {}", file.display()))?,
        )
        .with_context(|| format!("invalid walker file {}", file.display()))?;
        let policy = GreedyPolicy::load(&dir.join(WALKER_NET), None)?;
        let poses = w
            .library
            .pose
            .iter()
            .map(|p| p.targets())
            .collect::<Result<Vec<_>, _>>()?;
        if policy.q_network().n_outputs() != poses.len() {
            bail!(
                "walker {}: the network has {} outputs but the library {} poses",
                dir.display(),
                policy.q_network().n_outputs(),
                poses.len()
            );
        }
        Ok(WalkerGait {
            name: format!("walker:{}", dir.display()),
            policy,
            poses,
            task: w.task,
            wall_distance_m: w.wall_distance_m,
        })
    }
}

impl Gait for WalkerGait {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn control_dt_s(&self) -> f64 {
        self.task.action_time_s
    }

    fn start(&mut self, _world: &mut World) -> Result<()> {
        Ok(())
    }

    fn tick(&mut self, world: &mut World, sensors: &Sensors) -> Result<()> {
        let obs = walk_observation(sensors, self.task.deviation_limit_deg);
        let a = self.policy.act(&obs, &ActionMask::all(self.poses.len()));
        world.set_targets_clamped(&self.poses[a]);
        Ok(())
    }

    fn wall_distance_m(&self) -> Option<f64> {
        self.wall_distance_m
    }
}

/// Where a `walk learn` run keeps one action time.
pub fn walker_dir(out: &Path, action_time_s: f64) -> PathBuf {
    out.join(format!("at-{:.2}", action_time_s))
}
