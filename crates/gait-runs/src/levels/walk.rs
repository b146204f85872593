//! Level 2: walking as a [`Level`] over the poses of a library, one walker per action
//! time, its trials (the paper's 10 of 5 s and a harder, perturbed test), and the
//! learned walker as a [`Gait`].

use std::path::{Path, PathBuf};

use gait_env::{ActionMask, Env};
use gait_learn::dqn::GreedyPolicy;
use gait_learn::nn::Network;
use gait_learn::{Policy, derive_seed_indexed};
use gait_robot::{Joints, RobotModel};
use gait_sim::{Sensors, SimConfig, World};
use gait_tasks::{DistanceFrom, PoseLibrary, WalkEnv, WalkObserver, WalkTaskConfig};
use serde::{Deserialize, Serialize};

use crate::eval::trials::Gait;
use crate::runner::error::{Result, ResultExt, RunError, io, parse};
use crate::runner::fall::FallChoice;
use crate::runner::level::{Check, Keep, Learned, Level, PhysicsSteps, Purpose};
use crate::runner::preset::Preset;

pub use crate::runner::preset::{WalkLearning, paper_walk_dqn};

/// What one walker run found.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WalkerResult {
    /// Action time, seconds.
    pub action_time_s: f64,
    /// Whether a greedy episode ever covered the distance.
    pub reached: bool,
    /// Environment steps until a greedy episode first covered it (the paper's
    /// iterations to converge), if it did; on a course, until one first walked on
    /// ([`COURSE_KEEP_SHARE`] of it).
    pub iterations_to_converge: Option<u64>,
    /// The kept greedy episode's progress by the robot's own account, metres (degrees
    /// for a turn; absent when none was kept, and in runs written before it was
    /// recorded).
    #[serde(default)]
    pub kept_distance_m: Option<f64>,
    /// Environment steps of the run.
    pub steps: u64,
    /// The fastest greedy episode: pose ids in order.
    pub poses_used: Vec<u8>,
    /// Its time to cover the distance by the sonars, seconds.
    pub time_to_goal_s: Option<f64>,
    /// Its ground-truth distance when the sonars said "covered", metres.
    pub truth_distance_m: Option<f64>,
    /// Wall time of the run, over every invocation that worked on it, seconds.
    pub wall_s: f64,
    /// Physics steps the run simulated, over every invocation that worked on it (a
    /// resumed run adds to what the interrupted one spent); zero in runs written
    /// before they were counted.
    #[serde(default)]
    pub physics: PhysicsSteps,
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
    /// Whether it covered the goal distance (absent in runs written before a course
    /// could keep an episode that did not: those kept only episodes that did).
    #[serde(default = "covered")]
    pub reached: bool,
    /// How far it came by the robot's own account (the task's measure,
    /// [`WalkTaskConfig::progress`]): metres, or degrees for a turn (0 in runs written
    /// before it was recorded).
    #[serde(default)]
    pub distance_m: f64,
}

fn covered() -> bool {
    true
}

/// A course's greedy episode is kept if it walked at least this share of the course
/// upright, without a fall or a deviation, even if it did not finish: the furthest
/// such episode until one finishes, then the fastest finisher.
pub const COURSE_KEEP_SHARE: f64 = 0.25;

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

impl WalkerFile {
    /// The walker description of the walker directory `dir` (its [`WALKER_FILE`]).
    /// Its task's action time is held to the one rule
    /// ([`gait_tasks::check_action_time`]): a file edited by hand to an action
    /// time of 1e9 s is refused, not run for ever.
    pub fn read(dir: &Path) -> Result<WalkerFile> {
        let file = dir.join(WALKER_FILE);
        let walker: WalkerFile = serde_json::from_str(
            &std::fs::read_to_string(&file).map_err(io("reading walker", &file))?,
        )
        .map_err(parse("invalid walker file", &file))?;
        let t = walker.task.action_time_s;
        if let Err(rule) = gait_tasks::check_action_time(t) {
            return Err(RunError::Parse {
                what: "invalid walker file",
                path: file,
                message: format!("task.action_time_s = {t}: {rule}"),
            });
        }
        Ok(walker)
    }
}

/// Walking at one action time as a [`Level`]: cover the goal distance by the sonars
/// (`WalkEnv`), the fastest greedy episode kept. On a course (a distance by odometry)
/// an episode that walked [`COURSE_KEEP_SHARE`] of it is kept too, the furthest first,
/// so that a walker that walks on but not yet to the end is not lost.
pub struct WalkLevel<'a> {
    robot: &'a RobotModel,
    sim: &'a SimConfig,
    library: &'a PoseLibrary,
    learning: &'a WalkLearning,
    fall: &'a FallChoice,
    task: WalkTaskConfig,
    /// The greedy checks' perturbed episodes (`walk_learning.check_perturbed_episodes`),
    /// made at the first check that needs them.
    perturbed: Option<WalkEnv>,
}

impl<'a> WalkLevel<'a> {
    /// The walk of `preset` at `action_time_s` over the poses of `library`.
    pub fn new(
        robot: &'a RobotModel,
        preset: &'a Preset,
        library: &'a PoseLibrary,
        fall: &'a FallChoice,
        action_time_s: f64,
    ) -> Self {
        let task = WalkTaskConfig {
            action_time_s,
            ..preset.walk.clone()
        };
        WalkLevel::with_task(robot, preset, library, fall, task)
    }

    /// The level-2 `task` (an activity of the preset's, its action time its own) over
    /// the poses of `library`, learned as `preset` learns its walk.
    pub fn with_task(
        robot: &'a RobotModel,
        preset: &'a Preset,
        library: &'a PoseLibrary,
        fall: &'a FallChoice,
        task: WalkTaskConfig,
    ) -> Self {
        let task = WalkTaskConfig {
            progress_discount: preset
                .walk_learning
                .progress_discount
                .unwrap_or(preset.walk_dqn.gamma),
            ..task
        };
        WalkLevel {
            robot,
            sim: &preset.sim,
            library,
            learning: &preset.walk_learning,
            fall,
            task,
            perturbed: None,
        }
    }

    /// One greedy episode of `policy` on `env` from the reset of `seed`.
    fn episode(
        &self,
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
                let reached = step.reward.term("goal").is_some_and(|g| g > 0.0);
                let (walked, goal) = env.progress(&step.info);
                let walked_on = self.task.distance_from == DistanceFrom::Odometry
                    && !step.info.truth_fell
                    && step.reward.term("fall").unwrap_or(0.0) == 0.0
                    && step.reward.term("deviation").unwrap_or(0.0) == 0.0
                    && walked >= COURSE_KEEP_SHARE * goal;
                return Ok(Check {
                    success: reached || walked_on,
                    rejected: false,
                    // A finisher's time (under the course's limit) beats any distance.
                    score: if reached { time_s } else { 1e6 + goal - walked },
                    outcome: WalkEpisode {
                        actions,
                        time_s,
                        truth_distance_m: step.info.truth_distance_m,
                        reached,
                        distance_m: walked,
                    },
                });
            }
            obs = step.observation;
        }
    }
}

/// States a training bank holds for each activity it is made from.
pub const START_BANK_STATES: usize = 8;

/// The span of simulated time an activity runs before its state is banked, seconds.
pub const START_BANK_SPAN_S: [f64; 2] = [0.6, 2.4];

/// How far each joint of a banked run's start is perturbed, degrees: as the harder
/// trials' starts.
pub const START_BANK_PERTURBATION_DEG: f64 = 2.0;

/// States to start training episodes from (`walk_learning.train_start_from`): each
/// of the activities learned in `dirs`, in turn, is run `per_dir` times from
/// StandInit perturbed by [`START_BANK_PERTURBATION_DEG`] for a random whole number
/// of its actions within [`START_BANK_SPAN_S`], and the state it ends in is kept
/// unless it fell (by ground truth; a fallen run is drawn again, up to four times).
/// All draws come from `seed`. A directory without a learned activity is refused by
/// name.
pub fn start_bank(
    robot: &RobotModel,
    sim: &SimConfig,
    dirs: &[PathBuf],
    per_dir: usize,
    seed: u64,
) -> Result<Vec<gait_sim::Snapshot>> {
    use rand::Rng;
    let mut world = World::new(robot, sim.clone())?;
    let mut bank = Vec::new();
    for (i, dir) in dirs.iter().enumerate() {
        let mut gait = load_activity(dir, robot)
            .with_context(|| format!("walk_learning.train_start_from[{i}]"))?;
        let dt = gait.control_dt_s();
        let mut kept = 0;
        for attempt in 0..4 * per_dir as u64 {
            if kept == per_dir {
                break;
            }
            let draw = derive_seed_indexed(seed, &format!("bank {i}"), attempt);
            let mut rng = gait_env::derive_rng(draw, "span");
            let [lo, hi] = START_BANK_SPAN_S;
            let ticks = rng.random_range((lo / dt).ceil() as u64..=(hi / dt).floor() as u64);
            world.reset_with_seed(draw);
            world.hold_perturbed_stand(
                START_BANK_PERTURBATION_DEG,
                gait_env::derive_seed(draw, "perturbation"),
                crate::eval::trials::PERTURB_SETTLE_S,
            )?;
            gait.start(&mut world)?;
            for _ in 0..ticks {
                let s = world.sense();
                gait.tick(&mut world, &s)?;
                world.run_for(dt)?;
            }
            if !world.ground_truth().fell {
                bank.push(world.snapshot());
                kept += 1;
            }
        }
    }
    Ok(bank)
}

/// What one perturbed start from which a check misses the goal costs in its score:
/// more than the time of an episode (`walk.max_episode_s` allows 600 s at most), so
/// that of two checks that reached the goal the one that reached it from more
/// perturbed starts is kept first; and little enough
/// that a check that reached the goal, even missing every one of the (at most 100)
/// perturbed starts, ranks before any that did not (1e6 plus the distance short of
/// the goal): a walk that only walks on is kept for want of a finisher, not before
/// one.
const PERTURBED_MISS_SCORE: f64 = 5e3;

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
        // The paper's activity is the walker; any other is named.
        if self.task.activity == gait_tasks::Activity::default() {
            format!("walker, action time {} s,", self.task.action_time_s)
        } else {
            let a = self.task.activity;
            format!("{a}, action time {} s,", self.task.action_time_s)
        }
    }

    fn make_env(&self, purpose: Purpose) -> Result<WalkEnv> {
        // Training episodes may be randomised; the greedy checks run the nominal task.
        let (sim, task) = match purpose {
            Purpose::Train => self.learning.training(self.sim, &self.task)?,
            Purpose::Check => (self.sim.clone(), self.task.clone()),
        };
        let world = World::new(self.robot, sim.clone())?;
        let mut env = WalkEnv::new(world, self.library, task, self.fall.detection())?;
        if purpose == Purpose::Train && !self.learning.train_start_from.is_empty() {
            let bank = start_bank(
                self.robot,
                &sim,
                &self.learning.train_start_from,
                START_BANK_STATES,
                derive_seed_indexed(0, "start bank", 0),
            )?;
            env.set_start_bank(bank, self.learning.train_start_from_share);
        }
        Ok(env)
    }

    fn check(
        &mut self,
        policy: &mut dyn Policy,
        env: &mut WalkEnv,
        seed: u64,
    ) -> Result<Check<WalkEpisode>> {
        let nominal = self.episode(policy, env, seed)?;
        let n = self.learning.check_perturbed_episodes;
        // Only a check that reached the goal is ranked by its perturbed starts.
        if n == 0 || !nominal.outcome.reached {
            return Ok(nominal);
        }
        // From the same perturbed starts at every check (the reset seeds below), so
        // that checks compare.
        let mut perturbed = match self.perturbed.take() {
            Some(env) => env,
            None => WalkEnv::new(
                World::new(self.robot, self.sim.clone())?,
                self.library,
                WalkTaskConfig {
                    start_perturbation_deg: self.learning.train_start_perturbation_deg,
                    ..self.task.clone()
                },
                self.fall.detection(),
            )?,
        };
        let mut missed = 0u32;
        for k in 0..n {
            let start = derive_seed_indexed(seed, "perturbed check", u64::from(k));
            // Reached, not walked on: a perturbed start counts by the goal.
            let episode = self.episode(policy, &mut perturbed, start)?;
            missed += u32::from(!episode.outcome.reached);
        }
        self.perturbed = Some(perturbed);
        Ok(Check {
            score: f64::from(missed) * PERTURBED_MISS_SCORE + nominal.score,
            ..nominal
        })
    }

    fn result(&self, learned: Learned<WalkEpisode>) -> WalkerFile {
        let kept = learned.kept.as_ref().map(|k| &k.outcome);
        let reached = kept.is_some_and(|k| k.reached);
        let result = WalkerResult {
            action_time_s: self.task.action_time_s,
            reached,
            iterations_to_converge: learned.steps_to_first_success,
            kept_distance_m: kept.map(|k| k.distance_m),
            steps: learned.steps,
            poses_used: kept.map_or_else(Vec::new, |g| {
                g.actions.iter().map(|&a| self.library.pose[a].id).collect()
            }),
            time_to_goal_s: kept.filter(|g| g.reached).map(|g| g.time_s),
            truth_distance_m: kept.map(|g| g.truth_distance_m),
            wall_s: learned.wall_s,
            physics: learned.physics,
        };
        WalkerFile {
            task: self.task.clone(),
            library: self.library.clone(),
            result,
            wall_distance_m: Some(self.sim.wall_distance_m),
        }
    }

    fn gait(dir: &Path, robot: &RobotModel) -> Result<Box<dyn Gait>> {
        Ok(Box::new(WalkerGait::load(dir, robot)?))
    }
}

/// A learned walker as a gait: every action time it reads the sensors, picks a pose
/// greedily and sends it to the servos.
pub struct WalkerGait {
    name: String,
    /// Made at the trial's start, when the robot's weight is known.
    observer: Option<WalkObserver>,
    policy: GreedyPolicy,
    poses: Vec<Joints<f64>>,
    /// The poses its task allows ([`gait_tasks::WalkTaskConfig::poses`]), as in
    /// training: a masked output was never learned.
    mask: ActionMask,
    library: PoseLibrary,
    task: WalkTaskConfig,
    wall_distance_m: Option<f64>,
    last_action: Option<usize>,
    /// Its trials measure its activity even when that is walking forward
    /// (`activity:DIR`).
    as_activity: bool,
    /// Subtracted from the inertial unit's yaw before the policy sees it, radians: a
    /// walker started at another heading (a level-3 task) sees its start as 0, as in
    /// training. 0 unless set.
    heading_offset: f64,
    /// A gesture's waves so far, read at each tick as its training read them at the
    /// end of each action.
    waves: gait_tasks::Waves,
    /// A posture or a gesture that has reached its goal by the robot's own account
    /// holds its last pose from then on, as its training episodes did
    /// ([`gait_tasks::WalkTaskConfig::posture_reached`]).
    done: bool,
    /// The library ids of the poses commanded since the trial's start.
    commanded: Vec<u8>,
    /// The feet's odometry since the start, for a walker that observes its drift
    /// ([`gait_tasks::WalkTaskConfig::observe_drift`]); read at each tick and between
    /// ticks ([`Gait::between_ticks`]), as its training read it within an action.
    odometry: Option<gait_sim::Odometry>,
}

impl WalkerGait {
    /// Loads a walker directory written by `walk learn`, for `robot`.
    pub fn load(dir: &Path, robot: &RobotModel) -> Result<WalkerGait> {
        let file = dir.join(WALKER_FILE);
        let w = WalkerFile::read(dir)?;
        let policy = GreedyPolicy::load(&dir.join(WALKER_NET), None)?;
        let poses = w
            .library
            .pose
            .iter()
            .map(|p| p.targets(robot))
            .collect::<Result<Vec<_>, _>>()?;
        // A start pose the library lacks, or a gesture on a robot without hands, is
        // refused by its field, as when the walker was learned.
        w.task
            .check_against(&w.library, robot)
            .with_context(|| format!("walker {}", file.display()))?;
        let mask = w
            .task
            .action_mask(&w.library)
            .with_context(|| format!("walker {}", file.display()))?;
        if policy.q_network().n_outputs() != poses.len() {
            return Err(RunError::WalkerMismatch {
                dir: dir.to_owned(),
                outputs: policy.q_network().n_outputs(),
                poses: poses.len(),
            });
        }
        // The observation's length does not depend on the robot's weight.
        let observed = WalkObserver::new(robot, &w.task, 1.0, poses.len())
            .space(robot)
            .dim();
        if policy.q_network().n_inputs() != observed {
            return Err(RunError::WalkerInputs {
                dir: dir.to_owned(),
                inputs: policy.q_network().n_inputs(),
                observed,
            });
        }
        Ok(WalkerGait {
            name: format!("walker:{}", dir.display()),
            observer: None,
            policy,
            poses,
            mask,
            library: w.library,
            task: w.task,
            wall_distance_m: w.wall_distance_m,
            last_action: None,
            as_activity: false,
            heading_offset: 0.0,
            waves: gait_tasks::Waves::default(),
            done: false,
            commanded: Vec::new(),
            odometry: None,
        })
    }
}

impl WalkerGait {
    /// The same walker as an activity (`activity:DIR`): named `name` in reports, its
    /// trials measuring its activity's goal even if it walks forward.
    pub fn as_activity(self, name: String) -> WalkerGait {
        WalkerGait {
            name,
            as_activity: true,
            ..self
        }
    }

    /// From now on the policy sees the inertial unit's yaw less `yaw_rad`: started at
    /// that heading, the walker acts as it learned to from its own start.
    pub fn set_heading_offset(&mut self, yaw_rad: f64) {
        self.heading_offset = yaw_rad;
    }

    /// The pose library it acts with (action `a` is pose `library().pose[a]`).
    pub fn library(&self) -> &PoseLibrary {
        &self.library
    }

    /// The action of the last tick, if it has ticked.
    pub fn last_action(&self) -> Option<usize> {
        self.last_action
    }

    /// The action time, seconds.
    pub fn action_time_s(&self) -> f64 {
        self.task.action_time_s
    }
}

impl Gait for WalkerGait {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn control_dt_s(&self) -> f64 {
        self.task.action_time_s
    }

    fn start(&mut self, world: &mut World) -> Result<()> {
        let weight = world.robot_weight_n();
        self.observer = Some(WalkObserver::new(
            world.robot(),
            &self.task,
            weight,
            self.poses.len(),
        ));
        self.last_action = None;
        self.waves = gait_tasks::Waves::default();
        self.done = false;
        self.commanded.clear();
        self.odometry =
            (self.task.observe_drift).then(|| gait_sim::Odometry::about(self.task.odometry));
        Ok(())
    }

    fn tick(&mut self, world: &mut World, sensors: &Sensors) -> Result<()> {
        let observer = match &self.observer {
            Some(o) => o,
            None => {
                self.start(world)?;
                self.observer.as_ref().expect("made by start")
            }
        };
        // The hand is read in the torso's own heading frame, as in training, whatever
        // heading the walker was started at.
        let hand = if self.task.activity.reads_hand() {
            let hand = gait_tasks::right_hand_up_out_cm(world, sensors);
            self.waves.update(hand);
            hand
        } else {
            [0.0; 2]
        };
        let mut offset = *sensors;
        offset.imu.yaw = gait_tasks::wrap_rad(offset.imu.yaw - self.heading_offset);
        let seen = if self.heading_offset == 0.0 {
            sensors
        } else {
            &offset
        };
        let feet_moved_m = match &mut self.odometry {
            Some(odometry) => {
                odometry.update(world, sensors);
                gait_tasks::TaskState::feet_of(odometry, self.heading_offset)
            }
            None => [[0.0; 2]; 2],
        };
        let state = gait_tasks::TaskState {
            hand_up_out_cm: hand,
            strokes: self.waves.strokes(),
            feet_moved_m,
        };
        let obs = observer.observe_task(seen, self.last_action, &state);
        if self.task.activity.holds() {
            let weight = world.robot_weight_n();
            let load = sensors.fsr.map(|f| f.total() / weight);
            let height = world.torso_over_feet_m(sensors);
            self.done = self.done
                || (self.last_action.is_some()
                    && self
                        .task
                        .posture_reached(height, load, self.waves.strokes()));
            if self.done {
                return Ok(());
            }
        }
        let a = self.policy.act(&obs, &self.mask);
        self.task.send_pose(world, &self.poses[a]);
        self.last_action = Some(a);
        self.commanded.push(self.library.pose[a].id);
        Ok(())
    }

    fn between_ticks(&mut self, world: &mut World, sensors: &Sensors) -> Result<()> {
        if let Some(odometry) = &mut self.odometry {
            odometry.update(world, sensors);
        }
        Ok(())
    }

    fn wall_distance_m(&self) -> Option<f64> {
        self.wall_distance_m
    }

    fn activity(&self) -> Option<crate::eval::trials::ActivityGoal> {
        (self.as_activity || self.task.activity != gait_tasks::Activity::default())
            .then(|| crate::eval::trials::ActivityGoal::of(&self.task))
    }

    fn poses_commanded(&self) -> Option<&[u8]> {
        Some(&self.commanded)
    }

    fn start_posture(&self) -> Option<Joints<f64>> {
        let id = self.task.start_pose?;
        let k = self.library.pose.iter().position(|p| p.id == id)?;
        Some(self.poses[k])
    }
}

/// A learned walker is what a level-3 task acts through ([`gait_tasks::GotoEnv`]).
impl gait_tasks::Walker for WalkerGait {
    fn control_dt_s(&self) -> f64 {
        Gait::control_dt_s(self)
    }
    fn start_posture(&self) -> Option<Joints<f64>> {
        Gait::start_posture(self)
    }
    fn set_heading_offset(&mut self, yaw_rad: f64) {
        WalkerGait::set_heading_offset(self, yaw_rad);
    }
    fn start(&mut self, world: &mut World) -> std::result::Result<(), gait_tasks::WalkerError> {
        Ok(Gait::start(self, world)?)
    }
    fn tick(
        &mut self,
        world: &mut World,
        sensors: &Sensors,
    ) -> std::result::Result<(), gait_tasks::WalkerError> {
        Ok(Gait::tick(self, world, sensors)?)
    }
    fn between_ticks(
        &mut self,
        world: &mut World,
        sensors: &Sensors,
    ) -> std::result::Result<(), gait_tasks::WalkerError> {
        Ok(Gait::between_ticks(self, world, sensors)?)
    }
}

/// Where a `walk learn` run keeps one action time: `at-0.15`, with two decimals when
/// they say the value exactly and all the digits it needs otherwise (`at-0.102`), so
/// that two action times never share a folder.
///
/// ```
/// use std::path::Path;
/// use gait_runs::walk::walker_dir;
/// assert_eq!(walker_dir(Path::new("w"), 0.15), Path::new("w/at-0.15"));
/// assert_eq!(walker_dir(Path::new("w"), 0.1), Path::new("w/at-0.10"));
/// assert_eq!(walker_dir(Path::new("w"), 0.102), Path::new("w/at-0.102"));
/// ```
pub fn walker_dir(out: &Path, action_time_s: f64) -> PathBuf {
    let two = format!("{action_time_s:.2}");
    let label = if two.parse::<f64>() == Ok(action_time_s) {
        two
    } else {
        action_time_s.to_string()
    };
    out.join(format!("at-{label}"))
}
/// Where an activity run keeps its walker, inside the run directory.
pub const WALKER_DIR: &str = "walker";

/// Loads the activity learned in `dir` as a gait (`activity:DIR`); a directory that
/// holds no activity run, or a forward walker, is refused by name.
pub fn load_activity(dir: &Path, robot: &RobotModel) -> Result<WalkerGait> {
    let walker = dir.join(WALKER_DIR);
    let file = walker.join(WALKER_FILE);
    if !file.is_file() {
        return Err(RunError::argument(
            "gait",
            format!("\"activity:{}\"", dir.display()),
            format!(
                "{} holds no learned activity (no {WALKER_DIR}/{WALKER_FILE}); `gaitlab activity learn` writes one",
                dir.display()
            ),
        ));
    }
    Ok(WalkerGait::load(&walker, robot)?.as_activity(format!("activity:{}", dir.display())))
}
