//! Level 2: walk 8 cm as fast as possible as a sequence of poses (paper section 3.4).

use gait_env::{ActionMask, BoxSpace, Env, EnvError, EnvId, Reward, Step};
use gait_robot::{JointId, Joints, RobotModel};
use gait_sim::{Sensors, World};
use serde::{Deserialize, Serialize};

use crate::error::{TaskError, invalid};
use crate::{CHECK_EVERY_S, FallDetection, PoseLibrary, backend};

/// Settings of the walk task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WalkTaskConfig {
    /// Time the world runs after a pose is sent to the servos, seconds (a multiple of
    /// the physics step). The paper's sweep: 0.10, 0.15, 0.20, 0.25. Default 0.15.
    pub action_time_s: f64,
    /// Distance the sonars must see covered for the goal, metres. Paper: 0.08.
    pub goal_distance_m: f64,
    /// What the sonars' distance is measured from: the chest that carries them (the
    /// paper's reading, the default) or the feet ([`DistanceFrom`]).
    pub distance_from: DistanceFrom,
    /// Torso yaw beyond which the robot has deviated, degrees. Paper: 10.
    pub deviation_limit_deg: f64,
    /// Pose calls before the episode is truncated. Default 60.
    pub max_episode_steps: u32,
    /// Reward of covering the distance (terminal). Paper: +10.
    pub reward_goal: f32,
    /// Reward of a fall (terminal). Paper: -10.
    pub reward_fall: f32,
    /// Reward of leaving the deviation limit (terminal). Paper: -10.
    pub reward_deviation: f32,
    /// Once the sonars say the distance is covered, the last pose is held this long
    /// and the goal is paid only if the robot is still standing (a fall meanwhile pays
    /// the fall reward), seconds. The paper has no hold (0, the default): its reward
    /// also pays a lunge of the chest toward the wall that ends in a fall.
    pub goal_hold_s: f64,
    /// If set, the goal also needs the torso upright at the end of the hold (both
    /// TorsoAngleX and TorsoAngleY within this many degrees) with the distance still
    /// covered, so that leaning the chest toward the wall does not count as walking.
    /// The paper has no such check (none, the default).
    pub goal_upright_deg: Option<f64>,
    /// Weight of a `progress` reward term, potential-based shaping (Ng, Harada and
    /// Russell 1999): `w * (discount * Φ(s') - Φ(s))` with the potential Φ the sonars'
    /// distance covered in centimetres (counted between 0 and the goal distance) and 0
    /// in every terminal state, so that the term cannot change which policy is best: a
    /// lean toward the wall that ends in a fall gives back what it was paid. The paper
    /// has none (0, the default).
    pub progress_per_cm: f32,
    /// The discount γ of the shaping. With the learner's discount the term is
    /// potential-based and changes no optimal policy; with 1 (the default) its sum over
    /// an episode that ends is still zero, but under a learner's discount γ < 1 it pays
    /// about (1 - γ) Φ a step for standing ahead, a bias toward progress. gaitlab's
    /// walk runs set it: the learner's discount unless `walk_learning.progress_discount`
    /// says otherwise. Not read from preset files.
    #[serde(skip)]
    pub progress_discount: f32,
    /// Each episode starts from StandInit plus a random offset of up to this many
    /// degrees on every joint, held for [`START_SETTLE_S`] (the offsets are drawn from
    /// the reset's seed), so that a walker learns from more than one start posture.
    /// The paper has none (0, the default). gaitlab's walk runs set it for training
    /// from `walk_learning.train_start_perturbation_deg`; not read from preset files.
    #[serde(skip)]
    pub start_perturbation_deg: f64,
}

/// What the walk's distance to the wall is measured from. Both read the sonars; neither
/// reads ground truth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DistanceFrom {
    /// The sonars' reading as it is, the distance from the chest to the wall (the
    /// paper reads the sonars through the memory proxy). Bowing or leaning the chest
    /// toward the wall counts as distance covered.
    #[default]
    Chest,
    /// The sonars' reading plus how far the sonars are ahead of the feet, computed by
    /// forward kinematics from the joint encoders and the inertial unit
    /// ([`World::sonar_lead_over_feet_m`]): the distance from the feet to the wall, which
    /// only steps change.
    Feet,
}

/// How long a perturbed start posture (`start_perturbation_deg`) is held before the
/// episode begins, seconds (as gaitlab's robust trials).
pub const START_SETTLE_S: f64 = 0.3;

impl Default for WalkTaskConfig {
    fn default() -> Self {
        WalkTaskConfig {
            action_time_s: 0.15,
            goal_distance_m: 0.08,
            distance_from: DistanceFrom::Chest,
            deviation_limit_deg: 10.0,
            max_episode_steps: 60,
            reward_goal: 10.0,
            reward_fall: -10.0,
            reward_deviation: -10.0,
            goal_hold_s: 0.0,
            goal_upright_deg: None,
            progress_per_cm: 0.0,
            progress_discount: 1.0,
            start_perturbation_deg: 0.0,
        }
    }
}

/// What a walk step tells beside the observation.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkInfo {
    /// Distance covered by the sonars' account (mean of the two), measured from
    /// [`WalkTaskConfig::distance_from`], metres.
    pub sonar_distance_m: f64,
    /// Distance covered by ground truth (torso forward displacement), metres.
    pub truth_distance_m: f64,
    /// Torso yaw from the inertial unit, degrees.
    pub yaw_deg: f64,
    /// Simulated time of the episode, seconds.
    pub sim_time_s: f64,
    /// The ground truth's fall rule.
    pub truth_fell: bool,
    /// When the sonars first said the distance was covered in this step (before any
    /// hold), seconds of episode time.
    pub covered_at_s: Option<f64>,
}

/// The joints of the observation, in the paper's order (section 3.4.4): hip pitch,
/// knee pitch, ankle pitch and ankle roll of the left leg, then of the right one.
pub fn walk_state_joints(robot: &RobotModel) -> [JointId; 8] {
    let [l, r] = &robot.legs;
    [
        l.hip_pitch,
        l.knee_pitch,
        l.ankle_pitch,
        l.ankle_roll,
        r.hip_pitch,
        r.knee_pitch,
        r.ankle_pitch,
        r.ankle_roll,
    ]
}

/// The paper's 11 state values from a sensor reading: the 8 leg angles of
/// [`walk_state_joints`] (radians), the two sonar distances (metres), and the deviation
/// flag (+1, or -1 once the inertial unit's yaw has left +-`deviation_limit_deg`).
pub fn walk_observation(state: &[JointId; 8], s: &Sensors, deviation_limit_deg: f64) -> Vec<f32> {
    let deviated = s.imu.yaw.abs().to_degrees() > deviation_limit_deg;
    let mut obs: Vec<f32> = state.iter().map(|&j| s.joints[j] as f32).collect();
    obs.extend([
        s.sonar[0] as f32,
        s.sonar[1] as f32,
        if deviated { -1.0 } else { 1.0 },
    ]);
    obs
}

/// The level-2 environment: one action per pose of a library, the 11 values of the
/// paper's state (8 leg angles in radians, 2 sonar distances in metres, the deviation
/// flag), reward terms `goal`, `fall`, `deviation`.
///
/// Version history: v1, the paper's task.
pub struct WalkEnv {
    id: EnvId,
    world: World,
    config: WalkTaskConfig,
    poses: Vec<Joints<f64>>,
    state_joints: [JointId; 8],
    fall: FallDetection,
    space: BoxSpace,
    action_steps: usize,
    running: bool,
    steps: u32,
    next_seed: u64,
    sonar_start: f64,
    torso_start_x: f64,
    /// The shaping potential after the last step: sonar distance covered, clamped to
    /// [0, goal], metres.
    potential_m: f64,
}

impl WalkEnv {
    /// A walk task on `world` with the poses of `library` as actions.
    pub fn new(
        world: World,
        library: &PoseLibrary,
        config: WalkTaskConfig,
        fall: FallDetection,
    ) -> Result<WalkEnv, TaskError> {
        let action_steps = world
            .config()
            .steps_per(config.action_time_s, "walk.action_time_s")?;
        if !(config.goal_distance_m > 0.0 && config.goal_distance_m < 0.5) {
            return Err(invalid(
                "walk.goal_distance_m",
                config.goal_distance_m,
                "must be in (0, 0.5) m",
            ));
        }
        if !(config.deviation_limit_deg > 0.0 && config.deviation_limit_deg < 180.0) {
            return Err(invalid(
                "walk.deviation_limit_deg",
                config.deviation_limit_deg,
                "must be in (0, 180)",
            ));
        }
        if config.max_episode_steps == 0 {
            return Err(invalid("walk.max_episode_steps", 0, "must be at least 1"));
        }
        if !(config.goal_hold_s >= 0.0 && config.goal_hold_s <= 10.0) {
            return Err(invalid(
                "walk.goal_hold_s",
                config.goal_hold_s,
                "must be in [0, 10] s",
            ));
        }
        if !(config.progress_per_cm >= 0.0 && config.progress_per_cm <= 100.0) {
            return Err(invalid(
                "walk.progress_per_cm",
                config.progress_per_cm,
                "must be in [0, 100]",
            ));
        }
        if !(config.progress_discount > 0.0 && config.progress_discount <= 1.0) {
            return Err(invalid(
                "walk.progress_discount",
                config.progress_discount,
                "must be in (0, 1]",
            ));
        }
        if !(config.start_perturbation_deg >= 0.0 && config.start_perturbation_deg <= 20.0) {
            return Err(invalid(
                "walk.start_perturbation_deg",
                config.start_perturbation_deg,
                "must be in [0, 20]",
            ));
        }
        let poses = library
            .pose
            .iter()
            .map(|p| p.targets(world.robot()))
            .collect::<Result<Vec<_>, _>>()?;
        if poses.is_empty() {
            return Err(TaskError::EmptyLibrary);
        }
        let robot = world.robot();
        let state_joints = walk_state_joints(robot);
        let mut low: Vec<f32> = state_joints
            .iter()
            .map(|&j| robot.joint_range[j][0] as f32 - 0.05)
            .collect();
        let mut high: Vec<f32> = state_joints
            .iter()
            .map(|&j| robot.joint_range[j][1] as f32 + 0.05)
            .collect();
        low.extend([
            robot.sonar.min_range_m as f32,
            robot.sonar.min_range_m as f32,
            -1.0,
        ]);
        let far = robot.sonar.no_echo_m.max(robot.sonar.max_range_m) as f32;
        high.extend([far, far, 1.0]);
        Ok(WalkEnv {
            id: EnvId::new("NaoWalk", 1),
            world,
            config,
            poses,
            state_joints,
            fall,
            space: BoxSpace::new(low, high),
            action_steps,
            running: false,
            steps: 0,
            next_seed: 0,
            sonar_start: 0.0,
            torso_start_x: 0.0,
            potential_m: 0.0,
        })
    }

    /// The simulated world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The settings.
    pub fn config(&self) -> &WalkTaskConfig {
        &self.config
    }

    fn deviated(&self, s: &Sensors) -> bool {
        s.imu.yaw.abs().to_degrees() > self.config.deviation_limit_deg
    }

    fn observe(&self, s: &Sensors) -> Vec<f32> {
        walk_observation(&self.state_joints, s, self.config.deviation_limit_deg)
    }

    /// The pose targets of each action.
    pub fn poses(&self) -> &[Joints<f64>] {
        &self.poses
    }

    /// The distance to the wall by the sonars, measured from `config.distance_from`.
    fn wall_distance(&mut self, s: &Sensors) -> f64 {
        let chest = (s.sonar[0] + s.sonar[1]) / 2.0;
        match self.config.distance_from {
            DistanceFrom::Chest => chest,
            DistanceFrom::Feet => chest + self.world.sonar_lead_over_feet_m(s),
        }
    }

    fn info(&mut self, s: &Sensors) -> WalkInfo {
        let sonar_distance_m = self.sonar_start - self.wall_distance(s);
        let truth = self.world.ground_truth();
        WalkInfo {
            sonar_distance_m,
            truth_distance_m: truth.torso_pos[0] - self.torso_start_x,
            yaw_deg: s.imu.yaw.to_degrees(),
            sim_time_s: self.world.time(),
            truth_fell: truth.fell,
            covered_at_s: None,
        }
    }
}

impl Env for WalkEnv {
    type Info = WalkInfo;

    fn id(&self) -> &EnvId {
        &self.id
    }

    fn observation_space(&self) -> &BoxSpace {
        &self.space
    }

    fn n_actions(&self) -> usize {
        self.poses.len()
    }

    fn action_mask(&self) -> ActionMask {
        ActionMask::all(self.poses.len())
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f32>, EnvError> {
        let seed = seed.unwrap_or(self.next_seed);
        self.next_seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        self.world.reset_with_seed(seed);
        if self.config.start_perturbation_deg > 0.0 {
            // A stream apart from the sensor noise, which the reset seed drives.
            let stream = gait_env::derive_seed(seed, "start perturbation");
            self.world
                .hold_perturbed_stand(self.config.start_perturbation_deg, stream, START_SETTLE_S)
                .map_err(|e| backend(&self.id, e))?;
        }
        self.running = true;
        self.steps = 0;
        let s = self.world.sense();
        self.sonar_start = self.wall_distance(&s);
        self.torso_start_x = self.world.ground_truth().torso_pos[0];
        self.potential_m = 0.0;
        Ok(self.observe(&s))
    }

    fn step(&mut self, action: usize) -> Result<Step<WalkInfo>, EnvError> {
        if !self.running {
            return Err(EnvError::NeedsReset {
                id: self.id.clone(),
            });
        }
        if action >= self.poses.len() {
            return Err(EnvError::ActionOutOfRange {
                action,
                n_actions: self.poses.len(),
            });
        }
        self.steps += 1;
        self.world.set_targets_clamped(&self.poses[action]);
        self.world
            .step_n(self.action_steps)
            .map_err(|e| backend(&self.id, e))?;
        let mut s = self.world.sense();
        let mut info = self.info(&s);
        let mut fell = self.fall.fallen(&s, info.truth_fell);
        let deviated = self.deviated(&s);
        let mut goal =
            !fell && !deviated && info.sonar_distance_m >= self.config.goal_distance_m - 1e-9;
        let covered_at = goal.then_some(info.sim_time_s);
        if goal && self.config.goal_hold_s > 0.0 {
            // Covered: hold the pose and check that the robot stays up (every 20 ms).
            let chunk = self.world.config().steps_near(CHECK_EVERY_S);
            let checks = (self.config.goal_hold_s / (chunk as f64 * self.world.config().timestep_s))
                .round() as usize;
            for _ in 0..checks.max(1) {
                self.world.step_n(chunk).map_err(|e| backend(&self.id, e))?;
                s = self.world.sense();
                info = self.info(&s);
                if self.fall.fallen(&s, info.truth_fell) {
                    fell = true;
                    goal = false;
                    break;
                }
            }
        }
        if goal && let Some(limit) = self.config.goal_upright_deg {
            let upright = s.imu.angle_x.abs().to_degrees() <= limit
                && s.imu.angle_y.abs().to_degrees() <= limit;
            goal = upright && info.sonar_distance_m >= self.config.goal_distance_m - 1e-9;
        }
        info.covered_at_s = covered_at;
        let terminated = goal || fell || deviated;
        // A terminal state has potential 0, so the discounted shaping of an episode
        // that ends sums to minus the start's potential (0) and cannot change which
        // policy is best: a lunge that ends in a fall gives back what it was paid.
        let potential = if terminated {
            0.0
        } else {
            info.sonar_distance_m
                .clamp(0.0, self.config.goal_distance_m)
        };
        let discount = f64::from(self.config.progress_discount);
        let progress_cm = (discount * potential - self.potential_m) * 100.0;
        self.potential_m = potential;
        let c = &self.config;
        let mut reward = Reward::new()
            .with("goal", if goal { c.reward_goal } else { 0.0 })
            .with("fall", if fell { c.reward_fall } else { 0.0 })
            .with(
                "deviation",
                if deviated && !fell {
                    c.reward_deviation
                } else {
                    0.0
                },
            );
        if c.progress_per_cm > 0.0 {
            reward = reward.with("progress", c.progress_per_cm * progress_cm as f32);
        }
        let truncated = !terminated && self.steps >= c.max_episode_steps;
        self.running = !(terminated || truncated);
        Ok(Step {
            observation: self.observe(&s),
            reward,
            terminated,
            truncated,
            info,
        })
    }
}
