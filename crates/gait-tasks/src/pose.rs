//! Level 1: learn a pose that puts one foot's ZMP into a region of its sole
//! (paper section 3.3, figures 5-6).

use gait_env::{ActionMask, BoxSpace, Discrete, Env, EnvError, EnvId, Reward, Step};
use gait_robot::{ControlledJoint, Joints, RobotModel, Side};
use gait_sim::{Sensors, SimConfig, World};
use serde::{Deserialize, Serialize};

use crate::error::{TaskError, invalid};
use crate::stepping::{PoseReading, StepGoal};
use crate::{BaseModules, FallDetection, backend};

/// A rectangle of a sole in the paper's ZMP frame: x across the foot (robot's right
/// positive), y along it (front positive), centimetres from the FSR rectangle's centre.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseRegion {
    /// `[min, max]` across the foot, cm.
    pub x_cm: [f64; 2],
    /// `[min, max]` along the foot, cm.
    pub y_cm: [f64; 2],
}

impl PoseRegion {
    /// Whether a ZMP `[x, y]` in cm lies inside (edges included).
    pub fn contains(&self, zmp_cm: [f64; 2]) -> bool {
        (self.x_cm[0]..=self.x_cm[1]).contains(&zmp_cm[0])
            && (self.y_cm[0]..=self.y_cm[1]).contains(&zmp_cm[1])
    }

    /// The centre, cm.
    pub fn centre(&self) -> [f64; 2] {
        [
            (self.x_cm[0] + self.x_cm[1]) / 2.0,
            (self.y_cm[0] + self.y_cm[1]) / 2.0,
        ]
    }
}

/// A pose target: a foot and a region of its sole for its ZMP (the paper's 12), and
/// for a stepping pose what the other foot must read ([`StepGoal`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseTarget {
    /// The paper's number, 1-12 (1-6 right sole, 7-12 the same on the left), or a
    /// stepping pose's, 13-20 ([`PoseTarget::stepping`]).
    pub id: u8,
    /// The foot whose ZMP is measured (a stepping pose's stance foot).
    pub foot: Side,
    /// Where its ZMP must be.
    pub region: PoseRegion,
    /// What the other foot must read (stepping poses; none for the paper's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<StepGoal>,
    /// Where the torso must be, `[min, max]` cm above the stance foot's ankle frame by
    /// forward kinematics of the encoders and the inertial unit (the crouch,
    /// [`PoseTarget::crouch`]); none: anywhere.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torso_cm: Option<[f64; 2]>,
    /// Where a hand must be (the hello poses, [`PoseTarget::hello`]); none: anywhere.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hand: Option<crate::HandGoal>,
}

impl PoseTarget {
    /// The paper's pose `id` (1-12), section 3.3.1: poses 1-6 on the right sole,
    /// 7-12 the same regions on the left sole.
    ///
    /// ```
    /// use gait_tasks::PoseTarget;
    /// let p4 = PoseTarget::paper(4).unwrap();
    /// assert_eq!(p4.region.y_cm, [4.25, 4.75]);
    /// assert_eq!(PoseTarget::paper(10).unwrap().region, p4.region);
    /// assert!(PoseTarget::paper(13).is_none());
    /// ```
    pub fn paper(id: u8) -> Option<PoseTarget> {
        let centre = [-0.25, 0.25];
        let region = |x_cm, y_cm| PoseRegion { x_cm, y_cm };
        if !(1..=12).contains(&id) {
            return None;
        }
        let r = match (id - 1) % 6 + 1 {
            1 => region(centre, centre),
            2 => region(centre, [1.25, 1.75]),
            3 => region(centre, [2.75, 3.25]),
            4 => region(centre, [4.25, 4.75]),
            5 => region([0.75, 1.25], [1.75, 2.25]),
            _ => region([-1.25, -0.75], [1.75, 2.25]),
        };
        let foot = if id <= 6 { Side::Right } else { Side::Left };
        Some(PoseTarget {
            id,
            foot,
            region: r,
            step: None,
            torso_cm: None,
            hand: None,
        })
    }

    /// All 12 of the paper's targets.
    pub fn all_paper() -> Vec<PoseTarget> {
        (1..=12).filter_map(PoseTarget::paper).collect()
    }
}

/// An extra joint for the base modules beyond Table 1, or new limits for one of
/// Table 1's joints (preset `gait`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExtraJoint {
    /// A joint's name in the robot's file, or a leg role written `SIDE.ROLE`
    /// (`left.hip_pitch`: the same preset on any robot).
    pub joint: String,
    /// Lowest target, degrees.
    pub min_deg: f64,
    /// Highest target, degrees.
    pub max_deg: f64,
    /// Change of its target per module call, degrees, if not `pose.step_deg` (an arm
    /// that swings through 120° for a gesture). None: `pose.step_deg`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_deg: Option<f64>,
}

/// Settings of the pose task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PoseTaskConfig {
    /// Change of a joint target per base-module call, degrees. Paper: 1.
    pub step_deg: f64,
    /// Simulated time after each module call before the state is read, seconds
    /// (a multiple of the physics step). Default 0.1 (the paper's action time).
    pub module_time_s: f64,
    /// Once the target ZMP enters its region the targets are held this long; the goal
    /// is paid if the ZMP is still inside at the end (no fall meanwhile), seconds. Default 1.5:
    /// with both feet down the split of the load between them relaxes over about a
    /// second (MuJoCo's soft friction lets internal forces creep), so a shorter hold
    /// accepts postures whose ZMP is only passing through.
    pub settle_s: f64,
    /// Module calls before the episode is truncated. Default 100.
    pub max_episode_steps: u32,
    /// Reward of reaching the region (terminal). Paper: +10.
    pub reward_goal: f32,
    /// Reward of a fall (terminal). Paper: -10.
    pub reward_fall: f32,
    /// Joints added to Table 1's ten; an entry that names one of Table 1's joints
    /// gives it these limits instead.
    pub extra_joints: Vec<ExtraJoint>,
    /// Adds the lateral-lean synergy (both AnkleRolls +, both HipRolls -) within this
    /// many degrees of zero (beyond the paper; `tuned`: 10). None: not added.
    pub lean_max_deg: Option<f64>,
    /// Adds the squat synergy (both KneePitches +2 steps, both HipPitches and
    /// AnklePitches -1 each: the torso lowers and stays upright) with the knees up to
    /// this many degrees above StandInit's (beyond the paper; `activities`' crouch: 70).
    /// None: not added.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub squat_max_deg: Option<f64>,
    /// Appends each module joint's servo target, scaled to [-1, 1] inside its limits,
    /// to the observation, which makes it Markov (beyond the paper; `tuned`: true).
    pub observe_targets: bool,
    /// Weight of the `progress` reward term: this many reward units per centimetre by
    /// which a step brings the target foot's ZMP closer to its region (a shaping
    /// term after Ng, Harada and Russell 1999, with the distance as potential). 0 (the
    /// paper, the default): no such term.
    pub progress_per_cm: f32,
    /// The goal asks the ZMP to be this far inside the region's edges at the end of
    /// the hold, cm, so that a pose found at an edge still lands inside when it is
    /// commanded directly from StandInit (`tuned`: 0.1). 0 (the paper, the default).
    pub goal_margin_cm: f64,
}

impl Default for PoseTaskConfig {
    fn default() -> Self {
        PoseTaskConfig {
            step_deg: 1.0,
            module_time_s: 0.1,
            settle_s: 1.5,
            max_episode_steps: 100,
            reward_goal: 10.0,
            reward_fall: -10.0,
            extra_joints: Vec::new(),
            lean_max_deg: None,
            squat_max_deg: None,
            observe_targets: false,
            progress_per_cm: 0.0,
            goal_margin_cm: 0.0,
        }
    }
}

impl PoseTaskConfig {
    /// Checks every setting against `robot` and the physics of `sim`, without building
    /// a world: the error names the field and the value. A run calls it before it
    /// writes anything.
    pub fn validate(&self, robot: &RobotModel, sim: &SimConfig) -> Result<(), TaskError> {
        self.modules(robot, sim).map(|_| ())
    }

    /// The base modules these settings give on `robot`, and the physics steps of one
    /// module call.
    fn modules(
        &self,
        robot: &RobotModel,
        sim: &SimConfig,
    ) -> Result<(BaseModules, usize), TaskError> {
        let config = self;
        let module_steps = sim.steps_per(config.module_time_s, "pose.module_time_s")?;
        if config.module_time_s > 10.0 {
            return Err(invalid(
                "pose.module_time_s",
                config.module_time_s,
                "must be at most 10 s",
            ));
        }
        if !(config.step_deg > 0.0 && config.step_deg <= 10.0) {
            return Err(invalid(
                "pose.step_deg",
                config.step_deg,
                "must be in (0, 10] degrees",
            ));
        }
        if !(config.goal_margin_cm >= 0.0 && config.goal_margin_cm < 0.25) {
            return Err(invalid(
                "pose.goal_margin_cm",
                config.goal_margin_cm,
                "must be in [0, 0.25) cm",
            ));
        }
        if !(config.settle_s >= 0.0 && config.settle_s <= 5.0) {
            return Err(invalid(
                "pose.settle_s",
                config.settle_s,
                "must be in [0, 5] s",
            ));
        }
        if !(1..=100_000).contains(&config.max_episode_steps) {
            return Err(invalid(
                "pose.max_episode_steps",
                config.max_episode_steps,
                "must be 1 to 100000",
            ));
        }
        for (field, v) in [
            ("pose.reward_goal", config.reward_goal),
            ("pose.reward_fall", config.reward_fall),
            ("pose.progress_per_cm", config.progress_per_cm),
        ] {
            if !(v.is_finite() && v.abs() <= 1000.0) {
                return Err(invalid(field, v, "must be finite, within ±1000"));
            }
        }
        let mut joints: Vec<ControlledJoint> = robot.controlled.clone();
        let mut own_steps = Vec::new();
        for (i, e) in config.extra_joints.iter().enumerate() {
            let joint = robot.joint_or_role(&e.joint).ok_or_else(|| {
                invalid(
                    format!("pose.extra_joints[{i}].joint"),
                    format!("{:?}", e.joint),
                    "is not a joint of the robot or a leg role (left.hip_pitch, right.knee_pitch, ...)",
                )
            })?;
            let [lo, hi] = robot.joint_range[joint];
            let (min, max) = (e.min_deg.to_radians(), e.max_deg.to_radians());
            if !(min < max && min >= lo - 1e-9 && max <= hi + 1e-9) {
                return Err(invalid(
                    format!("pose.extra_joints[{i}] ({}) limits", e.joint),
                    format!("[{}, {}] deg", e.min_deg, e.max_deg),
                    format!(
                        "must be increasing and inside [{:.2}, {:.2}] deg",
                        lo.to_degrees(),
                        hi.to_degrees()
                    ),
                ));
            }
            if let Some(step) = e.step_deg {
                if !(step > 0.0 && step <= 30.0) {
                    return Err(invalid(
                        format!("pose.extra_joints[{i}] ({}) step_deg", e.joint),
                        step,
                        "must be in (0, 30] degrees",
                    ));
                }
                own_steps.push((joint, step.to_radians()));
            }
            let c = ControlledJoint { joint, min, max };
            match joints.iter_mut().find(|j| j.joint == joint) {
                Some(table_1) => *table_1 = c,
                None => joints.push(c),
            }
        }
        let mut modules = BaseModules::new(&robot.joints, &joints, config.step_deg.to_radians());
        for (joint, step) in own_steps {
            modules = modules.with_step(joint, step);
        }
        if let Some(lean) = config.lean_max_deg {
            if !(lean > 0.0 && lean <= 30.0) {
                return Err(invalid(
                    "pose.lean_max_deg",
                    lean,
                    "must be in (0, 30] degrees",
                ));
            }
            modules =
                modules.with_lean(&robot.legs, lean.to_radians(), config.step_deg.to_radians());
        }
        if let Some(squat) = config.squat_max_deg {
            let knee = robot.legs[0].knee_pitch;
            let stand_knee = robot.stand_init[knee];
            let room = robot.joint_range[knee][1] - stand_knee;
            if !(squat > 0.0 && squat.to_radians() <= room + 1e-9) {
                return Err(invalid(
                    "pose.squat_max_deg",
                    squat,
                    format!(
                        "must be in (0, {:.1}] degrees (the knee's room above StandInit)",
                        room.to_degrees()
                    ),
                ));
            }
            modules = modules.with_squat(
                &robot.legs,
                stand_knee,
                squat.to_radians(),
                config.step_deg.to_radians(),
            );
        }
        Ok((modules, module_steps))
    }
}

/// What a pose step tells beside the observation.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseInfo {
    /// ZMP of the left and right foot, cm (`None` without load).
    pub zmp_cm: [Option<[f64; 2]>; 2],
    /// Whether the target is met now (the target foot's ZMP inside the region and,
    /// for a stepping pose, the swing foot inside its ranges).
    pub in_region: bool,
    /// What the robot reads of its feet now.
    pub reading: PoseReading,
    /// Simulated time of the episode, seconds.
    pub sim_time_s: f64,
    /// The ground truth's fall rule (for evaluation; the task uses its detector).
    pub truth_fell: bool,
}

/// The level-1 environment: the 20 (or more) base modules as actions, the ZMP of
/// both feet in cm as the observation (4 values; a stepping pose adds both feet's load
/// shares and the swing foot's place, 4 more), `goal` and `fall` reward terms.
///
/// Version history: v1, the paper's task with a settle time on the goal.
pub struct PoseEnv {
    id: EnvId,
    world: World,
    target: PoseTarget,
    config: PoseTaskConfig,
    modules: BaseModules,
    fall: FallDetection,
    space: BoxSpace,
    actions: Discrete,
    targets: Joints<f64>,
    module_steps: usize,
    settle_checks: usize,
    settle_chunk: usize,
    running: bool,
    steps: u32,
    next_seed: u64,
    last: PoseReading,
    start: Option<PoseStart>,
}

/// Where a pose task's episodes begin when it does not start from StandInit: a found
/// pose's posture, reached once and kept.
struct PoseStart {
    snapshot: gait_sim::Snapshot,
    targets: Joints<f64>,
}

/// How long the servo targets ramp from StandInit to a start posture, seconds.
const START_RAMP_S: f64 = 1.0;
/// How long a start posture is then held before its state is kept, seconds.
const START_HOLD_S: f64 = 1.0;

impl PoseEnv {
    /// A pose task for `target` on `world`. Fails on impossible settings (a module time
    /// that is no whole number of physics steps, an unknown extra joint, ...).
    pub fn new(
        world: World,
        target: PoseTarget,
        config: PoseTaskConfig,
        fall: FallDetection,
    ) -> Result<PoseEnv, TaskError> {
        let sim = world.config().clone();
        let (modules, module_steps) = config.modules(world.robot(), &sim)?;
        if target.hand.is_some() {
            crate::gesture::needs_hands(world.robot(), "pose", target.id, "places a hand")?;
        }
        // The settle time is checked every 20 ms (10 physics steps at 2 ms).
        let settle_chunk = sim.steps_per(sim.timestep_s * 10.0, "settle check")?;
        let settle_checks =
            ((config.settle_s / (settle_chunk as f64 * sim.timestep_s)).round() as usize).max(1);
        // Observation bounds: eq. 1-2 cannot leave the sensor rectangle.
        let mut low = Vec::new();
        let mut high = Vec::new();
        for layout in &world.robot().fsr {
            let hx = 100.0 * layout.column_spacing() / 2.0 + 0.01;
            let hy = 100.0 * layout.row_spacing() / 2.0 + 0.01;
            low.extend([-hx as f32, -hy as f32]);
            high.extend([hx as f32, hy as f32]);
        }
        if target.step.is_some() {
            // Both feet's load shares, the swing foot's ahead and lift, cm.
            low.extend([0.0, 0.0, -30.0, -30.0]);
            high.extend([2.0, 2.0, 30.0, 30.0]);
        }
        if target.is_turning() {
            // How far the swing foot is turned from the stance foot, degrees.
            low.push(-90.0);
            high.push(90.0);
        }
        if target.is_side() {
            // How far apart the feet are across the heading, cm.
            low.push(-30.0);
            high.push(60.0);
        }
        if target.torso_cm.is_some() {
            // The torso's height above the stance foot, cm.
            low.push(0.0);
            high.push(60.0);
        }
        if target.hand.is_some() {
            // The hand's height and how far out it is, cm.
            low.extend([-60.0, -60.0]);
            high.extend([60.0, 60.0]);
        }
        if config.observe_targets {
            let n = modules.lead_joints().len();
            low.extend(std::iter::repeat_n(-1.0f32, n));
            high.extend(std::iter::repeat_n(1.0f32, n));
        }
        let targets = world.robot().stand_init;
        let actions = Discrete::new(modules.len());
        Ok(PoseEnv {
            id: EnvId::new(format!("NaoPose{}", target.id), 1),
            world,
            target,
            config,
            modules,
            fall,
            space: BoxSpace::new(low, high),
            actions,
            targets,
            module_steps,
            settle_checks,
            settle_chunk,
            running: false,
            steps: 0,
            next_seed: 0,
            last: PoseReading::default(),
            start: None,
        })
    }

    /// Begins every episode from `posture` (servo targets, radians; pose `from`'s)
    /// instead of StandInit: a curriculum for a pose one or two joints away from a pose
    /// already found. The targets ramp there from StandInit over 1 s and hold 1 s; that
    /// state is kept and each reset restores it exactly (no ramp per episode). Fails
    /// if the robot falls on the way, by ground truth.
    pub fn start_from(&mut self, from: u8, posture: &Joints<f64>) -> Result<(), TaskError> {
        let world = &mut self.world;
        world.reset();
        world.ramp_targets(posture, START_RAMP_S)?;
        world.run_for(START_HOLD_S)?;
        if world.ground_truth().fell {
            return Err(TaskError::StartFalls {
                pose: self.target.id,
                from,
            });
        }
        self.start = Some(PoseStart {
            snapshot: world.snapshot(),
            targets: world.targets(),
        });
        self.running = false;
        Ok(())
    }

    /// The target of this task.
    pub fn target(&self) -> &PoseTarget {
        &self.target
    }

    /// The base modules (actions).
    pub fn modules(&self) -> &BaseModules {
        &self.modules
    }

    /// The current servo targets: the pose so far.
    pub fn targets(&self) -> &Joints<f64> {
        &self.targets
    }

    /// The simulated world (for pictures and evaluation).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The simulated world, mutably (for verification runs).
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// The observation: the ZMPs; for a stepping pose both feet's load shares and the
    /// swing foot's place (ahead, lift) relative to the stance foot, for a turning
    /// pose how far it is turned from it, for a side-step pose how far apart the feet
    /// are, for the crouches the torso's height and for a hello pose the hand's
    /// height and how far out it is; with `observe_targets` the scaled targets.
    fn observation(&self, r: &PoseReading) -> Vec<f32> {
        let mut obs = Vec::with_capacity(8);
        for z in r.zmp_cm {
            let [x, y] = z.unwrap_or([0.0, 0.0]);
            obs.extend([x as f32, y as f32]);
        }
        if self.target.step.is_some() {
            let stance = self.target.foot;
            obs.extend([
                r.load[0] as f32,
                r.load[1] as f32,
                r.swing_ahead_cm(stance).clamp(-30.0, 30.0) as f32,
                r.swing_lift_cm(stance).clamp(-30.0, 30.0) as f32,
            ]);
        }
        if self.target.is_turning() {
            obs.push(r.swing_turn_deg(self.target.foot).clamp(-90.0, 90.0) as f32);
        }
        if self.target.is_side() {
            obs.push(r.feet_apart_cm().clamp(-30.0, 60.0) as f32);
        }
        if self.target.torso_cm.is_some() {
            obs.push(r.torso_height_cm(self.target.foot).clamp(0.0, 60.0) as f32);
        }
        if let Some(h) = self.target.hand {
            obs.extend(
                r.hand_up_out_cm(h.side)
                    .map(|v| v.clamp(-60.0, 60.0) as f32),
            );
        }
        if self.config.observe_targets {
            for (j, min, max) in self.modules.lead_joints() {
                let t = self.targets[j];
                obs.push((2.0 * (t - min) / (max - min) - 1.0).clamp(-1.0, 1.0) as f32);
            }
        }
        obs
    }

    /// What the robot reads of its feet now.
    fn read(&mut self) -> (Sensors, PoseReading) {
        let s = self.world.sense();
        let r = PoseReading::sense(&mut self.world, &s);
        (s, r)
    }

    fn finish(
        &mut self,
        r: PoseReading,
        reward: Reward,
        terminated: bool,
        before_cm: f64,
    ) -> Step<PoseInfo> {
        self.last = r;
        let progress =
            self.config.progress_per_cm * (before_cm - self.target.distance_cm(&r)) as f32;
        let reward = reward.with(
            "progress",
            if self.config.progress_per_cm > 0.0 {
                progress
            } else {
                0.0
            },
        );
        let observation = self.observation(&r);
        let truncated = !terminated && self.steps >= self.config.max_episode_steps;
        self.running = !(terminated || truncated);
        let info = PoseInfo {
            in_region: self.target.met_by(&r, 0.0),
            zmp_cm: r.zmp_cm,
            reading: r,
            sim_time_s: self.world.time(),
            truth_fell: self.world.ground_truth().fell,
        };
        Step {
            observation,
            reward,
            terminated,
            truncated,
            info,
        }
    }
}

impl Env for PoseEnv {
    type Info = PoseInfo;

    fn id(&self) -> &EnvId {
        &self.id
    }

    fn observation_space(&self) -> &BoxSpace {
        &self.space
    }

    type Space = Discrete;

    fn action_space(&self) -> &Discrete {
        &self.actions
    }

    fn action_mask(&self) -> ActionMask {
        ActionMask::from_allowed(
            (0..self.modules.len())
                .map(|a| self.modules.allowed(a, &self.targets))
                .collect(),
        )
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f32>, EnvError> {
        let seed = seed.unwrap_or(self.next_seed);
        // The next unseeded reset continues a stream of its own (splitmix64 step).
        self.next_seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        match &self.start {
            Some(start) => {
                self.world.restore(&start.snapshot);
                self.world.reseed_noise(seed);
                self.targets = start.targets;
            }
            None => {
                self.world.reset_with_seed(seed);
                self.targets = self.world.robot().stand_init;
            }
        }
        self.world.set_targets_clamped(&self.targets);
        self.running = true;
        self.steps = 0;
        let (_, r) = self.read();
        self.last = r;
        Ok(self.observation(&r))
    }

    fn step(&mut self, action: usize) -> Result<Step<PoseInfo>, EnvError> {
        if !self.running {
            return Err(EnvError::NeedsReset {
                id: self.id.clone(),
            });
        }
        if action >= self.modules.len() {
            return Err(EnvError::ActionOutOfRange {
                action,
                n_actions: self.modules.len(),
            });
        }
        if !self.modules.allowed(action, &self.targets) {
            return Err(EnvError::MaskedAction { action });
        }
        self.steps += 1;
        let before = self.target.distance_cm(&self.last);
        self.modules.apply(action, &mut self.targets);
        self.world.set_targets_clamped(&self.targets);
        self.world
            .step_n(self.module_steps)
            .map_err(|e| backend(&self.id, e))?;
        let (mut s, mut r) = self.read();
        let goal = Reward::new()
            .with("goal", self.config.reward_goal)
            .with("fall", 0.0);
        let fall = Reward::new()
            .with("goal", 0.0)
            .with("fall", self.config.reward_fall);
        let none = Reward::new().with("goal", 0.0).with("fall", 0.0);
        if self.fall.fallen(&s, self.world.ground_truth().fell) {
            return Ok(self.finish(r, fall, true, before));
        }
        if self.target.met_by(&r, 0.0) {
            // A pose is a posture that holds: keep the targets for the settle time; the
            // goal is paid if the ZMP is still in the region once the servos have settled.
            for _ in 0..self.settle_checks {
                self.world
                    .step_n(self.settle_chunk)
                    .map_err(|e| backend(&self.id, e))?;
                s = self.world.sense();
                if self.fall.fallen(&s, self.world.ground_truth().fell) {
                    let r = PoseReading::sense(&mut self.world, &s);
                    return Ok(self.finish(r, fall, true, before));
                }
            }
            r = PoseReading::sense(&mut self.world, &s);
            if self.target.met_by(&r, self.config.goal_margin_cm) {
                return Ok(self.finish(r, goal, true, before));
            }
        }
        Ok(self.finish(r, none, false, before))
    }
}
