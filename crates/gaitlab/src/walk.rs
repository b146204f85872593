//! Level 2 runs: learn to walk with the poses of a library, one walker per action
//! time, and the learned walker as a gait for the evaluation harness.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use gait_env::{ActionMask, Env};
use gait_learn::derive_seed_indexed;
use gait_learn::dqn::{
    CHECKPOINT_FILE, Dqn, DqnConfig, GreedyPolicy, Outcome, TrainControl, train,
};
use gait_learn::nn::Network;
use gait_robot::{Joints, RobotModel};
use gait_sim::{SensorNoise, Sensors, SimConfig, World};
use gait_tasks::{PoseLibrary, WalkEnv, WalkTaskConfig, walk_observation};
use indicatif::ProgressBar;
use serde::{Deserialize, Serialize};

use crate::eval::Gait;
use crate::poses::FallChoice;
use crate::rundir::{write_atomic, write_json};

/// How level 2 is run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WalkLearning {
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

/// A greedy episode's outcome.
struct GreedyWalk {
    goal: bool,
    actions: Vec<usize>,
    time_s: f64,
    truth_distance_m: f64,
}

fn greedy_walk(policy: &mut GreedyPolicy, env: &mut WalkEnv, seed: u64) -> Result<GreedyWalk> {
    let mut obs = env.reset(Some(seed))?;
    let mut actions = Vec::new();
    loop {
        let a = policy.act(&obs, &env.action_mask());
        actions.push(a);
        let step = env.step(a)?;
        if step.done() {
            return Ok(GreedyWalk {
                goal: step.reward.term("goal").is_some_and(|g| g > 0.0),
                actions,
                time_s: step.info.covered_at_s.unwrap_or(step.info.sim_time_s),
                truth_distance_m: step.info.truth_distance_m,
            });
        }
        obs = step.observation;
    }
}

/// What every walker run of one `walk learn` shares.
pub struct WalkJob<'a> {
    /// The robot.
    pub robot: &'a RobotModel,
    /// Simulation settings.
    pub sim: &'a SimConfig,
    /// The pose library (the actions).
    pub library: &'a PoseLibrary,
    /// Task settings (the action time is set per run).
    pub task: &'a WalkTaskConfig,
    /// The level-2 DQN.
    pub dqn: &'a DqnConfig,
    /// Greedy checks, the shaping's discount, training randomisation.
    pub learning: &'a WalkLearning,
    /// Fall detection.
    pub fall: &'a FallChoice,
    /// Set by Ctrl-C.
    pub stop: Option<&'a AtomicBool>,
    /// Progress in environment steps.
    pub bar: &'a ProgressBar,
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

/// Learns one walker in `dir` (resuming from its checkpoint), keeping the greedy
/// policy with the fastest episode that covers the distance.
pub fn learn_walker(
    job: &WalkJob<'_>,
    action_time_s: f64,
    seed: u64,
    dir: &Path,
) -> Result<WalkerResult> {
    let file = dir.join(WALKER_FILE);
    if file.exists() {
        let w: WalkerFile = serde_json::from_str(&std::fs::read_to_string(&file)?)
            .with_context(|| format!("reading {}", file.display()))?;
        job.bar.inc(job.dqn.total_steps);
        return Ok(w.result);
    }
    let start = Instant::now();
    let task = WalkTaskConfig {
        action_time_s,
        progress_discount: job.learning.progress_discount.unwrap_or(job.dqn.gamma),
        ..job.task.clone()
    };
    let make = |sim: SimConfig, task: WalkTaskConfig| -> Result<WalkEnv> {
        let world = World::new(job.robot, sim)?;
        WalkEnv::new(world, job.library, task, job.fall.detection()).map_err(anyhow::Error::msg)
    };
    // Training episodes may be randomised; the greedy checks run the nominal task.
    let train_sim = SimConfig {
        noise: job.learning.train_noise.unwrap_or(job.sim.noise),
        ..job.sim.clone()
    };
    let train_task = WalkTaskConfig {
        start_perturbation_deg: job.learning.train_start_perturbation_deg,
        ..task.clone()
    };
    let mut env = make(train_sim, train_task)?;
    let mut eval_env = make(job.sim.clone(), task.clone())?;
    std::fs::create_dir_all(dir)?;
    let checkpoint = dir.join(CHECKPOINT_FILE);
    let mut dqn = if checkpoint.exists() {
        Dqn::load_checkpoint(&checkpoint, job.dqn.clone(), seed, &env)?
    } else {
        Dqn::new(job.dqn.clone(), seed, &env)?
    };
    let header = format!("# walker run, action time {action_time_s} s\nseed = {seed}\n\n");
    write_atomic(
        &dir.join("config.toml"),
        (header + &dqn.config().to_toml()).as_bytes(),
    )?;
    let eval_seed = derive_seed_indexed(seed, "walk-eval", 0);
    let total = job.dqn.total_steps;
    let every = job.learning.eval_every_steps;
    job.bar.inc(dqn.counters().steps);
    let mut best: Option<(GreedyWalk, GreedyPolicy)> = None;
    let mut converged = None;
    while dqn.counters().steps < total {
        let before = dqn.counters().steps;
        let next = ((before / every + 1) * every).min(total);
        let control = TrainControl {
            until_step: Some(next),
            run_dir: Some(dir),
            stop: job.stop,
        };
        if let Outcome::Interrupted { .. } = train(&mut dqn, &mut env, &control)? {
            bail!(
                "interrupted at step {}; run the same command to resume",
                dqn.counters().steps
            );
        }
        job.bar.inc(dqn.counters().steps - before);
        let mut policy = dqn.policy();
        let g = greedy_walk(&mut policy, &mut eval_env, eval_seed)?;
        if g.goal {
            converged.get_or_insert(dqn.counters().steps);
            if best.as_ref().is_none_or(|(b, _)| g.time_s < b.time_s) {
                best = Some((g, policy));
            }
        }
    }
    let ids = |actions: &[usize]| {
        actions
            .iter()
            .map(|&a| job.library.pose[a].id)
            .collect::<Vec<u8>>()
    };
    let result = WalkerResult {
        action_time_s,
        reached: best.is_some(),
        iterations_to_converge: converged,
        steps: dqn.counters().steps,
        poses_used: best
            .as_ref()
            .map_or_else(Vec::new, |(g, _)| ids(&g.actions)),
        time_to_goal_s: best.as_ref().map(|(g, _)| g.time_s),
        truth_distance_m: best.as_ref().map(|(g, _)| g.truth_distance_m),
        wall_s: start.elapsed().as_secs_f64(),
    };
    let policy = best.map_or_else(|| dqn.policy(), |(_, p)| p);
    policy.save(&dir.join(WALKER_NET))?;
    write_json(
        &file,
        &WalkerFile {
            task,
            library: job.library.clone(),
            result: result.clone(),
            wall_distance_m: Some(job.sim.wall_distance_m),
        },
    )?;
    Ok(result)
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
            .collect::<Result<Vec<_>, _>>()
            .map_err(anyhow::Error::msg)?;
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
