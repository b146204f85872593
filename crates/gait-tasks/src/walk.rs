//! Level 2: walk 8 cm as fast as possible as a sequence of poses (paper section 3.4),
//! and beyond the paper a course of metres measured by odometry, with an observation
//! that holds no distance, so that what is learned is a policy that repeats.

use gait_env::{ActionMask, BoxSpace, Discrete, Env, EnvError, EnvId, Reward, Step};
use gait_robot::{JointId, Joints, RobotModel};
use gait_sim::{Odometry, Sensors, SimConfig, Snapshot, StancePoint, World};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::activity::{Goals, ProgressWeights, Reading};
use crate::error::{TaskError, invalid};
use crate::{Activity, CHECK_EVERY_S, FallDetection, PoseLibrary, backend, wrap_deg};

/// Settings of the walk task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WalkTaskConfig {
    /// What the episode asks ([`Activity`]): the paper's walk forward (the default),
    /// or beyond it a walk backward, a side step or a turn in place. Any but walking
    /// forward measures its progress by odometry (`distance_from = "odometry"`).
    pub activity: Activity,
    /// The angle a turn must reach by the inertial unit's yaw, degrees (a turn only).
    /// Default 90.
    pub goal_turn_deg: f64,
    /// How far either foot may drift over the floor from where it stood during a turn
    /// in place, by odometry, metres: beyond it the turn has deviated (a turn only; a
    /// walk's deviation is its yaw and its line). Default 0.10.
    pub drift_limit_m: f64,
    /// How far the feet's midpoint may stray from a walk's line (or a side step's),
    /// by odometry, metres ([`Activity::across`]): beyond it the walk has deviated, as
    /// beyond the yaw limit, so that a walk forward that drifts sideways as it goes
    /// does not count as one. None (the paper, the default): only the yaw limits a
    /// walk. Needs `distance_from = "odometry"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub off_course_limit_m: Option<f64>,
    /// Cost of straying from a walk's line, a `line` reward term: each step costs this
    /// many reward units per metre the feet's midpoint stands off the line (by
    /// odometry) and per second, as `yaw_cost_per_deg_s` does for the heading, so that
    /// a walker learns to keep to its line before the limit ends its episode. 0 (the
    /// default).
    #[serde(skip_serializing_if = "is_zero")]
    pub off_course_cost_per_m_s: f32,
    /// Cost of drifting in place, a `drift` reward term (a turn, a posture or a
    /// gesture: what stays in place): each step costs this many reward units per
    /// metre either foot stands from where it stood (by odometry, as the drift limit
    /// reads it) and per second, so that a turn learns to keep its feet near where
    /// they were before the limit ends its episode. 0 (the default).
    #[serde(skip_serializing_if = "is_zero")]
    pub drift_cost_per_m_s: f32,
    /// Add to the observation where each foot stands from where it stood at the
    /// episode's start, by odometry (four values: the left foot's `[forward, left]`,
    /// then the right's, metres along the start's axes), so that a turn sees how far
    /// it has drifted, as the drift limit reads it. False (the default): the
    /// observation holds no position. Needs `distance_from = "odometry"` and an
    /// observation other than the paper's.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub observe_drift: bool,
    /// The point of the stance foot that odometry takes to stand still
    /// ([`StancePoint`]): the ankle (the default, the estimate before the choice) or
    /// the centre of pressure of its force sensors, about which a foot that twists or
    /// rolls onto its edge turns.
    #[serde(skip_serializing_if = "StancePoint::is_ankle")]
    pub odometry: StancePoint,
    /// Weight of a turn's `progress` reward term, per degree turned (as
    /// `progress_per_cm` for a walk). Default 0.
    pub progress_per_deg: f32,
    /// The torso's height above the feet that sitting down must get under, by forward
    /// kinematics of the encoders and the inertial unit, metres (sitting down only).
    /// Default 0.21: the crouch's ([`crate::PoseTarget::crouch`]; the NAO's
    /// StandInit holds its torso 0.268 m above the ankles).
    #[serde(skip_serializing_if = "is_sit_height")]
    pub sit_height_m: f64,
    /// The torso's height above the feet that standing up must reach, metres
    /// (standing up only). Default 0.26: within 1 cm of the NAO's StandInit.
    #[serde(skip_serializing_if = "is_stand_height")]
    pub stand_height_m: f64,
    /// The library poses the activity may command, by id: the others are masked out of
    /// its actions ([`WalkTaskConfig::action_mask`]), so that its exploration tries
    /// only the poses its motion is made of, as the paper builds an activity from the
    /// poses it needs. The network keeps one output a pose of the library, so that
    /// its mirror image and a level-3 task read it as any other walker. A listed pose
    /// the library lacks (level 1 may not find every pose) is left out; a list none
    /// of whose poses the library holds is refused. Empty (the default): every pose.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub poses: Vec<u8>,
    /// The library pose each episode starts from: commanded from StandInit over
    /// [`START_POSE_RAMP_S`] and held [`START_POSE_HOLD_S`] (standing up starts from
    /// the crouch, pose 24). None (the default): StandInit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_pose: Option<u8>,
    /// Weight of the hello gesture's `progress` reward term, per stroke of a wave
    /// ([`crate::Waves`]). Default 0.
    #[serde(skip_serializing_if = "is_zero")]
    pub progress_per_stroke: f32,
    /// Time the world runs after a pose is sent to the servos, seconds (a multiple of
    /// the physics step). The paper's sweep: 0.10, 0.15, 0.20, 0.25. Default 0.15.
    pub action_time_s: f64,
    /// How long the servo targets take to move from the last pose's to the new one's,
    /// linearly, at the start of each action, seconds (at most the action time;
    /// [`gait_sim::World::set_targets_ramped`]), as NAOqi's angle interpolation
    /// moves a joint over a time: a pose that asks for a large move then starts it
    /// gently instead of with the servo's whole torque. 0 (the paper, the default):
    /// the targets are sent at once.
    #[serde(skip_serializing_if = "is_zero_f64")]
    pub action_ramp_s: f64,
    /// Distance the robot must see covered for the goal (by the sonars or, with
    /// `distance_from = "odometry"`, by odometry), metres. Paper: 0.08.
    pub goal_distance_m: f64,
    /// What the sonars' distance is measured from: the chest that carries them (the
    /// paper's reading, the default) or the feet ([`DistanceFrom`]).
    pub distance_from: DistanceFrom,
    /// Torso yaw beyond which the robot has deviated, degrees. Paper: 10.
    pub deviation_limit_deg: f64,
    /// Pose calls before the episode is truncated. Default 60.
    pub max_episode_steps: u32,
    /// If set, the episode is truncated after this much simulated time instead (the
    /// pose calls it takes at the action time), seconds: a course's time limit that
    /// does not depend on the action time. None (the paper, the default).
    pub max_episode_s: Option<f64>,
    /// What the walker observes ([`WalkObservation`]). Default the paper's 11 values.
    pub observation: WalkObservation,
    /// How the `progress` term pays ([`Shaping`]). Default potential-based.
    pub shaping: Shaping,
    /// Reward per second of episode time, paid every step (negative: a cost of time,
    /// so that a faster walk earns more). 0 (the paper, the default).
    pub reward_per_s: f32,
    /// Cost of turning away from the start's heading, a `heading` reward term: each
    /// step costs this many reward units per degree of the inertial unit's yaw and per
    /// second, so that a walker learns to stay straight before the deviation limit
    /// ends its episode. 0 (the paper, the default).
    pub yaw_cost_per_deg_s: f32,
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
    /// Weight of a `progress` reward term, per centimetre covered. With
    /// [`Shaping::Potential`] it is potential-based shaping (Ng, Harada and Russell
    /// 1999): `w * (discount * Φ(s') - Φ(s))` with the potential Φ the distance covered
    /// in centimetres (counted between 0 and the goal distance) and 0 in every terminal
    /// state, so that the term cannot change which policy is best: a lean toward the
    /// wall that ends in a fall gives back what it was paid. With [`Shaping::Distance`]
    /// each step pays `w` times the centimetres it covered. The paper has none (0, the
    /// default).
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
    /// Each episode's servos are as stiff as the simulation's, times a factor drawn
    /// from the reset's seed within ±this many percent (the world is rebuilt for it):
    /// a walker learns against servos that differ from the model. 0, the default:
    /// the simulation's stiffness. Set like `start_perturbation_deg`, from
    /// `walk_learning.train_stiffness_spread_pct`; not read from preset files.
    #[serde(skip)]
    pub stiffness_spread_pct: f64,
    /// Each episode walks on one of these terrains, drawn uniformly from the reset's
    /// seed (bumps of its own drawn too; the world is rebuilt when it changes): a
    /// walker learns on more than one ground. Empty, the default: the simulation's
    /// terrain. Set from `walk_learning.train_terrains`; not read from preset files.
    #[serde(skip)]
    pub terrains: Vec<gait_sim::Terrain>,
}

// The fields added with sitting down, standing up and the hello gesture are left out
// of a task's TOML at their defaults, so that a run directory written before them
// still resumes (its header's task is compared as written).
fn is_sit_height(v: &f64) -> bool {
    *v == WalkTaskConfig::default().sit_height_m
}

fn is_stand_height(v: &f64) -> bool {
    *v == WalkTaskConfig::default().stand_height_m
}

fn is_zero(v: &f32) -> bool {
    *v == 0.0
}

fn is_zero_f64(v: &f64) -> bool {
    *v == 0.0
}

/// What the walk's distance is measured from. None of them reads ground truth.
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
    /// Odometry ([`Odometry::feet_forward_m`]): the midpoint of the two feet, placed by
    /// forward kinematics from the stance foot that the force sensors name, chained
    /// from step to step; read every 20 ms. No sonar, so no range limit: the distance
    /// of a course of metres.
    Odometry,
}

/// What a walker observes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WalkObservation {
    /// The paper's 11 values (section 3.4.4): 8 leg angles, the two sonar distances,
    /// the deviation flag ([`walk_observation`]).
    #[default]
    Paper,
    /// 17 values that hold no distance, for a course: the 8 leg angles of the paper and
    /// the two HipRolls (radians), the inertial unit's TorsoAngleX, TorsoAngleY and yaw
    /// (radians), its gyroscope's roll and pitch rates (rad/s; a stepping gait sways),
    /// and each foot's load on its force sensors as a share of m·g. Where the robot is
    /// on the course is not in it, so the policy is one that repeats.
    Gait,
    /// `Gait`'s 17 values and the pose last commanded, one-hot (one value a pose of the
    /// library; all 0 before the first): within a short action the servos have not
    /// reached their targets, so the angles alone do not say which pose is on its way.
    GaitAction,
}

/// How the `progress` term pays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shaping {
    /// Potential-based, given back in any terminal state (see
    /// [`WalkTaskConfig::progress_per_cm`]): for a distance a lean can fake.
    #[default]
    Potential,
    /// Each step pays the distance it covered, and nothing is given back: for
    /// odometry's feet, which a lean does not move. With `goal_upright_deg` set a step
    /// pays only if it ends with the torso upright within that many degrees.
    Distance,
}

/// How long a perturbed start posture (`start_perturbation_deg`) is held before the
/// episode begins, seconds (as gaitlab's robust trials).
pub const START_SETTLE_S: f64 = 0.3;

/// How long a start pose (`start_pose`) takes to be reached from StandInit, its
/// targets moved in a straight line every 20 ms, seconds.
pub const START_POSE_RAMP_S: f64 = 0.5;

/// How long a start pose is held once reached, before the episode begins (or its
/// perturbation), seconds.
pub const START_POSE_HOLD_S: f64 = 1.0;

/// A load on each foot of at least this share of m·g: both feet are down, as sitting
/// and standing postures must be.
pub const BOTH_FEET_LOAD: f64 = 0.2;

/// The right hand's `[up, out]` by forward kinematics of what `s` reads, in the
/// torso's heading frame, cm ([`crate::hand_up_out_cm`]); 0 without hands.
pub fn right_hand_up_out_cm(world: &mut World, s: &Sensors) -> [f64; 2] {
    let Some([_, right]) = world.hands_from_torso(s) else {
        return [0.0; 2];
    };
    crate::hand_up_out_cm(crate::heading_cm(right, s.imu.yaw), gait_robot::Side::Right)
}

/// The way to a start pose from StandInit: the targets moved in a straight line
/// every [`CHECK_EVERY_S`] over [`START_POSE_RAMP_S`], then held for
/// [`START_POSE_HOLD_S`]. It draws no sensor noise and no random number: from the same
/// StandInit it ends in the same state every time.
fn reach_pose(world: &mut World, to: &Joints<f64>) -> Result<(), gait_sim::SimError> {
    let from = world.robot().stand_init;
    let tick = CHECK_EVERY_S;
    let ticks = (START_POSE_RAMP_S / tick).round() as usize;
    for k in 1..=ticks {
        let f = k as f64 / ticks as f64;
        world.set_targets_clamped(&from.map(|j, v| v + f * (to[j] - v)));
        world.run_for(tick)?;
    }
    world.run_for(START_POSE_HOLD_S)
}

/// Brings a world just reset to StandInit to where an episode or a trial starts
/// ([`StartCache::start`]), for a world that starts from the same start pose again
/// and again (episode after episode, trial after trial). The way there from
/// StandInit is the same 1.5 s of physics every time ([`START_POSE_RAMP_S`] and
/// [`START_POSE_HOLD_S`]: no noise, no random draw), so it is simulated once, its end
/// copied whole ([`World::freeze`]) and put back at each later start
/// ([`World::thaw`]): the same state, bit for bit, without the physics. `stand_up`,
/// whose episodes are short, learned in 553 s with it (beside a build) where a
/// reproduction's run without it took 1 216 s, the network the same byte for byte
/// (docs/reproduce.md, "The activities and the task again, faster and the same").
///
/// A cache belongs to one world, or to worlds built alike; [`StartCache::clear`] it
/// when its world is rebuilt with other settings.
#[derive(Debug, Default)]
pub struct StartCache {
    reached: Option<(Joints<f64>, gait_sim::Frozen)>,
}

impl StartCache {
    /// Brings `world`, just reset with [`World::reset_with_seed`]`(noise_seed)`, to
    /// StandInit, or `pose` reached over [`START_POSE_RAMP_S`] and held for
    /// [`START_POSE_HOLD_S`] (simulated the first time, thawed after, the noise stream
    /// reseeded as the reset left it); with `perturb_deg` above 0, that posture plus a
    /// random offset of up to `perturb_deg` on every joint (drawn from `stream`) held
    /// for [`START_SETTLE_S`] ([`World::hold_perturbed`]).
    pub fn start(
        &mut self,
        world: &mut World,
        pose: Option<&Joints<f64>>,
        perturb_deg: f64,
        stream: u64,
        noise_seed: u64,
    ) -> Result<(), gait_sim::SimError> {
        if let Some(to) = pose {
            match &self.reached {
                Some((at, frozen)) if at == to => {
                    world.thaw(frozen);
                    world.reseed_noise(noise_seed);
                }
                _ => {
                    reach_pose(world, to)?;
                    self.reached = Some((*to, world.freeze()));
                }
            }
        }
        if perturb_deg > 0.0 {
            let posture = pose.copied().unwrap_or(world.robot().stand_init);
            world.hold_perturbed(&posture, perturb_deg, stream, START_SETTLE_S)?;
        }
        Ok(())
    }

    /// Forgets the state kept: the world was rebuilt with other settings.
    pub fn clear(&mut self) {
        self.reached = None;
    }
}

impl Default for WalkTaskConfig {
    fn default() -> Self {
        WalkTaskConfig {
            activity: Activity::default(),
            goal_turn_deg: 90.0,
            drift_limit_m: 0.10,
            off_course_limit_m: None,
            off_course_cost_per_m_s: 0.0,
            drift_cost_per_m_s: 0.0,
            observe_drift: false,
            odometry: StancePoint::Ankle,
            progress_per_deg: 0.0,
            sit_height_m: 0.21,
            stand_height_m: 0.26,
            poses: Vec::new(),
            start_pose: None,
            progress_per_stroke: 0.0,
            action_time_s: 0.15,
            action_ramp_s: 0.0,
            goal_distance_m: 0.08,
            distance_from: DistanceFrom::Chest,
            deviation_limit_deg: 10.0,
            max_episode_steps: 60,
            max_episode_s: None,
            observation: WalkObservation::Paper,
            shaping: Shaping::Potential,
            reward_per_s: 0.0,
            yaw_cost_per_deg_s: 0.0,
            reward_goal: 10.0,
            reward_fall: -10.0,
            reward_deviation: -10.0,
            goal_hold_s: 0.0,
            goal_upright_deg: None,
            progress_per_cm: 0.0,
            progress_discount: 1.0,
            start_perturbation_deg: 0.0,
            stiffness_spread_pct: 0.0,
            terrains: Vec::new(),
        }
    }
}

impl WalkTaskConfig {
    /// Checks every setting against the physics of `sim`, without building a world:
    /// the error names the field and the value. A run calls it before it writes
    /// anything.
    pub fn validate(&self, sim: &SimConfig) -> Result<(), TaskError> {
        self.checked(sim).map(|_| ())
    }

    /// The physics steps of one action and the pose calls an episode may make.
    fn checked(&self, sim: &SimConfig) -> Result<(usize, u32), TaskError> {
        let config = self;
        let action_steps = sim.steps_per(config.action_time_s, "walk.action_time_s")?;
        if !(config.action_ramp_s >= 0.0 && config.action_ramp_s <= config.action_time_s) {
            return Err(invalid(
                "walk.action_ramp_s",
                config.action_ramp_s,
                format!(
                    "must be in [0, walk.action_time_s = {}]",
                    config.action_time_s
                ),
            ));
        }
        if let Err(rule) = crate::check_action_time(config.action_time_s) {
            return Err(invalid("walk.action_time_s", config.action_time_s, rule));
        }
        // The sonars range to 2.55 m; a distance they measure must end well inside.
        let (longest, why) = match config.distance_from {
            DistanceFrom::Odometry => (20.0, "must be in (0, 20] m"),
            DistanceFrom::Chest | DistanceFrom::Feet => {
                (0.5, "must be in (0, 0.5] m by the sonars")
            }
        };
        if !(config.goal_distance_m > 0.0 && config.goal_distance_m <= longest) {
            return Err(invalid("walk.goal_distance_m", config.goal_distance_m, why));
        }
        let max_steps = match config.max_episode_s {
            Some(s) if s.is_finite() && s > 0.0 && s <= 600.0 => {
                (s / config.action_time_s).ceil() as u32
            }
            Some(s) => {
                return Err(invalid(
                    "walk.max_episode_s",
                    s,
                    "must be in (0, 600] seconds",
                ));
            }
            None => config.max_episode_steps,
        };
        if !config.activity.kind().may_use_sonars()
            && config.distance_from != DistanceFrom::Odometry
        {
            return Err(invalid(
                "walk.activity",
                config.activity,
                "measures its progress by odometry: set walk.distance_from = \"odometry\"",
            ));
        }
        // The angle turned is read within (-180, 180]: a larger goal could not be met.
        if !(config.goal_turn_deg > 0.0 && config.goal_turn_deg <= 180.0) {
            return Err(invalid(
                "walk.goal_turn_deg",
                config.goal_turn_deg,
                "must be in (0, 180] degrees",
            ));
        }
        if !(config.drift_limit_m > 0.0 && config.drift_limit_m <= 1.0) {
            return Err(invalid(
                "walk.drift_limit_m",
                config.drift_limit_m,
                "must be in (0, 1] m",
            ));
        }
        if let Some(limit) = config.off_course_limit_m {
            if !(limit > 0.0 && limit <= 10.0) {
                return Err(invalid(
                    "walk.off_course_limit_m",
                    limit,
                    "must be in (0, 10] m",
                ));
            }
            if config.distance_from != DistanceFrom::Odometry {
                return Err(invalid(
                    "walk.off_course_limit_m",
                    limit,
                    "is read by odometry: set walk.distance_from = \"odometry\"",
                ));
            }
        }
        for (field, v) in [
            ("walk.sit_height_m", config.sit_height_m),
            ("walk.stand_height_m", config.stand_height_m),
        ] {
            if !(v > 0.0 && v <= 2.0) {
                return Err(invalid(field, v, "must be in (0, 2] m"));
            }
        }
        if !(config.progress_per_stroke >= 0.0 && config.progress_per_stroke <= 100.0) {
            return Err(invalid(
                "walk.progress_per_stroke",
                config.progress_per_stroke,
                "must be in [0, 100]",
            ));
        }
        if !(config.progress_per_deg >= 0.0 && config.progress_per_deg <= 100.0) {
            return Err(invalid(
                "walk.progress_per_deg",
                config.progress_per_deg,
                "must be in [0, 100]",
            ));
        }
        if !(config.reward_per_s.is_finite() && config.reward_per_s.abs() <= 100.0) {
            return Err(invalid(
                "walk.reward_per_s",
                config.reward_per_s,
                "must be in [-100, 100]",
            ));
        }
        if !(config.off_course_cost_per_m_s >= 0.0 && config.off_course_cost_per_m_s <= 1000.0) {
            return Err(invalid(
                "walk.off_course_cost_per_m_s",
                config.off_course_cost_per_m_s,
                "must be in [0, 1000]",
            ));
        }
        if !(config.drift_cost_per_m_s >= 0.0 && config.drift_cost_per_m_s <= 1000.0) {
            return Err(invalid(
                "walk.drift_cost_per_m_s",
                config.drift_cost_per_m_s,
                "must be in [0, 1000]",
            ));
        }
        for (i, id) in config.poses.iter().enumerate() {
            if config.poses[..i].contains(id) {
                return Err(invalid(format!("walk.poses[{i}]"), id, "is listed twice"));
            }
        }
        if config.observe_drift {
            let rule = if config.distance_from != DistanceFrom::Odometry {
                Some("is read by odometry: set walk.distance_from = \"odometry\"")
            } else if config.observation == WalkObservation::Paper {
                Some(
                    "is added to an observation of a course: set walk.observation = \"gait\" or \"gait_action\"",
                )
            } else {
                None
            };
            if let Some(rule) = rule {
                return Err(invalid("walk.observe_drift", true, rule));
            }
        }
        if !(config.yaw_cost_per_deg_s >= 0.0 && config.yaw_cost_per_deg_s <= 10.0) {
            return Err(invalid(
                "walk.yaw_cost_per_deg_s",
                config.yaw_cost_per_deg_s,
                "must be in [0, 10]",
            ));
        }
        if !(config.deviation_limit_deg > 0.0 && config.deviation_limit_deg < 180.0) {
            return Err(invalid(
                "walk.deviation_limit_deg",
                config.deviation_limit_deg,
                "must be in (0, 180)",
            ));
        }
        if !(1..=100_000).contains(&config.max_episode_steps) {
            return Err(invalid(
                "walk.max_episode_steps",
                config.max_episode_steps,
                "must be 1 to 100000",
            ));
        }
        for (field, v) in [
            ("walk.reward_goal", config.reward_goal),
            ("walk.reward_fall", config.reward_fall),
            ("walk.reward_deviation", config.reward_deviation),
        ] {
            if !(v.is_finite() && v.abs() <= 1000.0) {
                return Err(invalid(field, v, "must be finite, within ±1000"));
            }
        }
        if let Some(d) = config.goal_upright_deg
            && !(d > 0.0 && d <= 90.0)
        {
            return Err(invalid(
                "walk.goal_upright_deg",
                d,
                "must be in (0, 90] degrees",
            ));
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
        if !(0.0..=50.0).contains(&config.stiffness_spread_pct) {
            return Err(invalid(
                "walk.stiffness_spread_pct",
                config.stiffness_spread_pct,
                "must be in [0, 50] %",
            ));
        }
        Ok((action_steps, max_steps))
    }

    /// How far an episode has come by the robot's own account, and its goal, in the
    /// activity's measure: metres walked in its direction, degrees turned its way, or
    /// metres the torso lowered (sitting down) or rose (standing up) since the start
    /// (`start_height_m`), against the distance to its goal height.
    ///
    /// ```
    /// use gait_tasks::{WalkTaskConfig, activity::{SIT_DOWN, TURN_RIGHT}};
    /// # let info = |distance_m, turned_deg| gait_tasks::WalkInfo { distance_m,
    /// #     truth_distance_m: 0.0, yaw_deg: 0.0, turned_deg, drift_m: 0.0, off_course_m: 0.0,
    /// #     torso_height_m: 0.25, load: [0.5, 0.5], strokes: 0,
    /// #     sim_time_s: 0.0, truth_fell: false, covered_at_s: None };
    /// let turn = WalkTaskConfig { activity: TURN_RIGHT, ..WalkTaskConfig::default() };
    /// assert_eq!(turn.progress(&info(0.1, -30.0), 0.0), (30.0, 90.0));
    /// assert_eq!(WalkTaskConfig::default().progress(&info(0.05, 4.0), 0.0), (0.05, 0.08));
    /// // Sitting down from 0.27 m: 2 cm lowered of the 6 cm to 0.21 m.
    /// let sit = WalkTaskConfig { activity: SIT_DOWN, ..WalkTaskConfig::default() };
    /// let (done, goal) = sit.progress(&info(0.0, 0.0), 0.27);
    /// assert!((done - 0.02).abs() < 1e-12 && (goal - 0.06).abs() < 1e-12);
    /// ```
    pub fn progress(&self, info: &WalkInfo, start_height_m: f64) -> (f64, f64) {
        self.activity
            .kind()
            .progress(&self.goals(), &info.reading(), start_height_m)
    }

    /// The goals its activity reads ([`crate::activity::Goals`]).
    pub fn goals(&self) -> Goals {
        Goals {
            distance_m: self.goal_distance_m,
            turn_deg: self.goal_turn_deg,
            sit_height_m: self.sit_height_m,
            stand_height_m: self.stand_height_m,
        }
    }

    /// Checks what these settings ask of `library` and `robot`: the listed poses name
    /// one of the library's ([`WalkTaskConfig::action_mask`]), the start pose is one
    /// of the library's (its index returned), and a gesture's robot names its hands.
    /// The error names the field and the value.
    pub fn check_against(
        &self,
        library: &PoseLibrary,
        robot: &RobotModel,
    ) -> Result<Option<usize>, TaskError> {
        self.action_mask(library)?;
        self.activity.kind().check_robot(robot, "walk.activity")?;
        let Some(id) = self.start_pose else {
            return Ok(None);
        };
        let ids: Vec<String> = library.pose.iter().map(|p| p.id.to_string()).collect();
        library
            .pose
            .iter()
            .position(|p| p.id == id)
            .map(Some)
            .ok_or_else(|| {
                invalid(
                    "walk.start_pose",
                    id,
                    format!("is not a pose of the library (it has {})", ids.join(", ")),
                )
            })
    }

    /// The actions these settings allow over `library` (action `k` commands its `k`-th
    /// pose): those of [`WalkTaskConfig::poses`] that it holds, or every pose when the
    /// list is empty. Refused when the list names none of the library's poses.
    pub fn action_mask(&self, library: &PoseLibrary) -> Result<ActionMask, TaskError> {
        if self.poses.is_empty() {
            return Ok(ActionMask::all(library.pose.len()));
        }
        let mask = ActionMask::from_allowed(
            library
                .pose
                .iter()
                .map(|p| self.poses.contains(&p.id))
                .collect(),
        );
        if mask.count_allowed() == 0 {
            let ids: Vec<String> = library.pose.iter().map(|p| p.id.to_string()).collect();
            return Err(invalid(
                "walk.poses",
                format!("{:?}", self.poses),
                format!("names no pose of the library (it has {})", ids.join(", ")),
            ));
        }
        Ok(mask)
    }

    /// Sends a pose's servo targets as these settings say: at once, or moving there
    /// over `action_ramp_s` as the physics steps of the action run. Training and a
    /// learned walker's gait both send their poses here, so that they act alike.
    pub fn send_pose(&self, world: &mut World, targets: &Joints<f64>) {
        if self.action_ramp_s > 0.0 {
            world.set_targets_ramped(targets, self.action_ramp_s);
        } else {
            world.set_targets_clamped(targets);
        }
    }

    /// Whether a posture or a gesture is where its goal asks, by the robot's own
    /// account: the torso's height above the feet (`torso_height_m`) at or past the
    /// activity's, or the strokes made, with both feet carrying [`BOTH_FEET_LOAD`] of
    /// m·g (`load`); always false for a walk or a turn. Its episode holds the last pose
    /// from there for `goal_hold_s` and pays the goal if it still is; a learned
    /// activity's gait, once there, holds its last pose too.
    ///
    /// ```
    /// use gait_tasks::{WalkTaskConfig, activity::SIT_DOWN};
    /// let sit = WalkTaskConfig { activity: SIT_DOWN, ..WalkTaskConfig::default() };
    /// assert!(sit.posture_reached(0.20, [0.5, 0.5], 0));
    /// assert!(!sit.posture_reached(0.20, [0.9, 0.1], 0), "one foot");
    /// assert!(!sit.posture_reached(0.25, [0.5, 0.5], 0));
    /// ```
    pub fn posture_reached(&self, torso_height_m: f64, load: [f64; 2], strokes: usize) -> bool {
        let now = Reading {
            torso_height_m,
            strokes,
            ..Reading::default()
        };
        let there = self.activity.holds() && self.activity.kind().at_goal(&self.goals(), &now);
        there && load.iter().all(|&l| l >= BOTH_FEET_LOAD)
    }

    /// The `progress` term's weight and the factor from the measure of
    /// [`WalkTaskConfig::progress`] to the unit it pays for: per centimetre of a walk
    /// or of the torso's height (100 a metre), per degree of a turn (1).
    fn progress_weight(&self) -> (f32, f64) {
        self.activity.kind().progress_weight(&ProgressWeights {
            per_cm: self.progress_per_cm,
            per_deg: self.progress_per_deg,
            per_stroke: self.progress_per_stroke,
        })
    }
}

/// What a walk step tells beside the observation.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkInfo {
    /// Distance covered by the robot's own account: the sonars' (mean of the two) or
    /// odometry's of the feet in the activity's direction (forward for a turn), as
    /// [`WalkTaskConfig::distance_from`] says, metres.
    pub distance_m: f64,
    /// Distance covered by ground truth (torso forward displacement), metres.
    pub truth_distance_m: f64,
    /// Torso yaw from the inertial unit, degrees.
    pub yaw_deg: f64,
    /// How far the inertial unit's yaw has turned since the episode began, degrees in
    /// (-180, 180], left (counter-clockwise) positive.
    pub turned_deg: f64,
    /// The farthest either foot has drifted over the floor since the episode began, by
    /// odometry, metres (0 when the distance is not odometry's).
    pub drift_m: f64,
    /// How far the feet's midpoint has strayed from a walk's line, by odometry, metres,
    /// left of the walk's direction positive ([`Activity::across`]); 0 in place or
    /// when the distance is not odometry's.
    pub off_course_m: f64,
    /// The torso's height above the lower foot's ankle frame, by forward kinematics of
    /// the encoders and the inertial unit, metres.
    pub torso_height_m: f64,
    /// Each foot's load on its force sensors as a share of m·g (left, right).
    pub load: [f64; 2],
    /// The hello gesture's strokes so far, by forward kinematics of the arm read at
    /// the end of each action ([`crate::Waves`]); 0 for any other activity.
    pub strokes: usize,
    /// Simulated time of the episode, seconds.
    pub sim_time_s: f64,
    /// The ground truth's fall rule.
    pub truth_fell: bool,
    /// When the sonars first said the distance was covered in this step (before any
    /// hold), seconds of episode time.
    pub covered_at_s: Option<f64>,
}

impl WalkInfo {
    /// What its activity is judged on ([`crate::activity::Reading`]).
    pub fn reading(&self) -> Reading {
        Reading {
            distance_m: self.distance_m,
            turned_deg: self.turned_deg,
            torso_height_m: self.torso_height_m,
            strokes: self.strokes,
        }
    }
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

/// A walker's observation of a sensor reading, as its task says
/// ([`WalkObservation`]); the environment and a learned walker's gait share it.
#[derive(Debug, Clone)]
pub struct WalkObserver {
    kind: WalkObservation,
    state: [JointId; 8],
    hip_roll: [JointId; 2],
    deviation_limit_deg: f64,
    weight_n: f64,
    n_actions: usize,
    /// Appends the gesture's hand and strokes (the hello gesture).
    gesture: bool,
    /// Appends each foot's displacement ([`WalkTaskConfig::observe_drift`]).
    drift: bool,
}

/// What an observation reads beside the sensors: the episode's own state, as the
/// environment (or a learned walker's gait) keeps it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TaskState {
    /// The right hand's `[up, out]`, centimetres ([`crate::hand_up_out_cm`]; a
    /// gesture's).
    pub hand_up_out_cm: [f64; 2],
    /// The gesture's strokes so far.
    pub strokes: usize,
    /// Each foot's displacement from where it stood at the start (left, right),
    /// `[forward, left]` metres along the start's axes, by odometry (read with
    /// [`WalkTaskConfig::observe_drift`]).
    pub feet_moved_m: [[f64; 2]; 2],
}

impl TaskState {
    /// The feet's displacement of `odometry`, whose frame has the world's axes, turned
    /// into the axes of a start at heading `heading_rad` (0: the world's).
    pub fn feet_of(odometry: &Odometry, heading_rad: f64) -> [[f64; 2]; 2] {
        let (sin, cos) = (-heading_rad).sin_cos();
        odometry
            .each_foot_moved_m()
            .map(|[x, y]| [cos * x - sin * y, sin * x + cos * y])
    }
}

impl WalkObserver {
    /// The observer of `config` on `robot`, whose weight is `weight_n` newtons, acting
    /// with `n_actions` poses.
    pub fn new(
        robot: &RobotModel,
        config: &WalkTaskConfig,
        weight_n: f64,
        n_actions: usize,
    ) -> WalkObserver {
        WalkObserver {
            kind: config.observation,
            state: walk_state_joints(robot),
            hip_roll: robot.legs.each_ref().map(|l| l.hip_roll),
            deviation_limit_deg: config.deviation_limit_deg,
            weight_n,
            n_actions,
            gesture: config.activity.reads_hand(),
            drift: config.observe_drift,
        }
    }

    /// The observation of `s`, the pose `last_action` last commanded (None before the
    /// first; only `gait_action` reads it). What the task's state adds reads as at the
    /// start ([`WalkObserver::observe_task`] with [`TaskState::default`]).
    pub fn observe(&self, s: &Sensors, last_action: Option<usize>) -> Vec<f32> {
        self.observe_task(s, last_action, &TaskState::default())
    }

    /// [`WalkObserver::observe`], and what the task's state adds: for a gesture the
    /// right hand's `[up, out]` (metres) and the strokes made as a share of the
    /// gesture's; with [`WalkTaskConfig::observe_drift`], each foot's displacement
    /// (metres, within ±1).
    pub fn observe_task(
        &self,
        s: &Sensors,
        last_action: Option<usize>,
        state: &TaskState,
    ) -> Vec<f32> {
        let mut obs = self.observe_kind(s, last_action);
        if self.gesture {
            obs.extend(
                state
                    .hand_up_out_cm
                    .map(|v| (v / 100.0).clamp(-1.0, 1.0) as f32),
            );
            obs.push((state.strokes as f64 / crate::HELLO_STROKES as f64).min(2.0) as f32);
        }
        if self.drift {
            obs.extend(
                state
                    .feet_moved_m
                    .as_flattened()
                    .iter()
                    .map(|v| v.clamp(-1.0, 1.0) as f32),
            );
        }
        obs
    }

    fn observe_kind(&self, s: &Sensors, last_action: Option<usize>) -> Vec<f32> {
        match self.kind {
            WalkObservation::Paper => walk_observation(&self.state, s, self.deviation_limit_deg),
            WalkObservation::GaitAction => {
                let mut obs = self.course(s);
                obs.extend(
                    (0..self.n_actions).map(|a| f32::from(u8::from(last_action == Some(a)))),
                );
                obs
            }
            WalkObservation::Gait => self.course(s),
        }
    }

    /// `Gait`'s 17 values.
    fn course(&self, s: &Sensors) -> Vec<f32> {
        let mut obs: Vec<f32> = self.joints().map(|&j| s.joints[j] as f32).collect();
        obs.extend([
            s.imu.angle_x as f32,
            s.imu.angle_y as f32,
            s.imu.yaw as f32,
            s.imu.gyro[0] as f32,
            s.imu.gyro[1] as f32,
            (s.fsr[0].total() / self.weight_n) as f32,
            (s.fsr[1].total() / self.weight_n) as f32,
        ]);
        obs
    }

    /// How the observation reads in the robot's mirror image ([`gait_robot::Mirror`]):
    /// entry `i` is `(k, sign)`, the mirror image's value `i` being `sign` times this
    /// observation's value `k`. It is a signed permutation, so that a network fed the
    /// mirror image of what it sees is the same network with its inputs permuted
    /// (`gait_learn::nn::Mlp::with_inputs_mapped`). Each joint reads its twin's
    /// angle, signed; the inertial unit's roll, yaw and roll rate change sign, its
    /// pitch and pitch rate do not; the feet's loads change places; the pose last
    /// commanded stays (action `a` of the mirror image is the mirror image of pose
    /// `a`); the feet's displacements change places, their leftward part its sign.
    /// None for what has no mirror here: the paper's observation (its two
    /// sonars and deviation flag) and a gesture's (one hand's).
    ///
    /// ```
    /// # let robot = gait_robot::RobotModel::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/nao/nao.toml")).unwrap();
    /// use gait_tasks::{WalkObservation, WalkObserver, WalkTaskConfig};
    /// let config = WalkTaskConfig { observation: WalkObservation::Gait, ..WalkTaskConfig::default() };
    /// let map = WalkObserver::new(&robot, &config, 50.0, 3).mirror(robot.mirror.as_ref().unwrap()).unwrap();
    /// assert_eq!(map.len(), 17);
    /// assert_eq!(map[12], (12, -1.0)); // the yaw
    /// assert_eq!(map[15], (16, 1.0)); // the left foot's load is the right one's
    /// ```
    pub fn mirror(&self, mirror: &gait_robot::Mirror) -> Option<Vec<(usize, f32)>> {
        if self.kind == WalkObservation::Paper || self.gesture {
            return None;
        }
        let joints: Vec<JointId> = self.joints().copied().collect();
        let mut map = joints
            .iter()
            .map(|&j| {
                let (twin, sign) = mirror.image(j);
                let k = joints.iter().position(|&o| o == twin)?;
                Some((k, sign as f32))
            })
            .collect::<Option<Vec<_>>>()?;
        let n = joints.len();
        // TorsoAngleX, TorsoAngleY, yaw, roll rate, pitch rate, left load, right load.
        map.extend([
            (n, -1.0),
            (n + 1, 1.0),
            (n + 2, -1.0),
            (n + 3, -1.0),
            (n + 4, 1.0),
            (n + 6, 1.0),
            (n + 5, 1.0),
        ]);
        if self.kind == WalkObservation::GaitAction {
            let base = map.len();
            map.extend((0..self.n_actions).map(|a| (base + a, 1.0)));
        }
        if self.drift {
            // The left foot's [forward, left], then the right's.
            let base = map.len();
            map.extend([
                (base + 2, 1.0),
                (base + 3, -1.0),
                (base, 1.0),
                (base + 1, -1.0),
            ]);
        }
        Some(map)
    }

    /// The joints the observation reads: the paper's 8, and the HipRolls for a course.
    fn joints(&self) -> impl Iterator<Item = &JointId> {
        let hip_rolls = match self.kind {
            WalkObservation::Paper => &self.hip_roll[..0],
            WalkObservation::Gait | WalkObservation::GaitAction => &self.hip_roll[..],
        };
        self.state.iter().chain(hip_rolls)
    }

    /// The observation's bounds for `robot`.
    pub fn space(&self, robot: &RobotModel) -> BoxSpace {
        let joint = |j: JointId, k: usize| robot.joint_range[j][k] as f32 + [-0.05, 0.05][k];
        let (mut low, mut high): (Vec<f32>, Vec<f32>) =
            self.joints().map(|&j| (joint(j, 0), joint(j, 1))).unzip();
        match self.kind {
            WalkObservation::Paper => {
                low.extend([
                    robot.sonar.min_range_m as f32,
                    robot.sonar.min_range_m as f32,
                    -1.0,
                ]);
                let far = robot.sonar.no_echo_m.max(robot.sonar.max_range_m) as f32;
                high.extend([far, far, 1.0]);
            }
            WalkObservation::Gait | WalkObservation::GaitAction => {
                let pi = std::f32::consts::PI;
                // Angles wrap at pi; rates and load shares are bounded by the physics of
                // a walk, not by a sensor: the bounds say what a step can read.
                low.extend([-pi, -pi, -pi, -20.0, -20.0, 0.0, 0.0]);
                high.extend([pi, pi, pi, 20.0, 20.0, 4.0, 4.0]);
                if self.kind == WalkObservation::GaitAction {
                    low.extend(std::iter::repeat_n(0.0, self.n_actions));
                    high.extend(std::iter::repeat_n(1.0, self.n_actions));
                }
            }
        }
        if self.gesture {
            low.extend([-1.0, -1.0, 0.0]);
            high.extend([1.0, 1.0, 2.0]);
        }
        if self.drift {
            low.extend([-1.0; 4]);
            high.extend([1.0; 4]);
        }
        BoxSpace::new(low, high)
    }
}

/// The level-2 environment: one action per pose of a library, the 11 values of the
/// paper's state (8 leg angles in radians, 2 sonar distances in metres, the deviation
/// flag), reward terms `goal`, `fall`, `deviation`.
///
/// Version history: v1, the paper's task.
pub struct WalkEnv {
    id: EnvId,
    world: World,
    /// The simulation's servo stiffness, about which episodes may draw theirs.
    base_stiffness: f64,
    config: WalkTaskConfig,
    poses: Vec<Joints<f64>>,
    /// The poses [`WalkTaskConfig::poses`] allows, one flag a library pose.
    mask: ActionMask,
    /// The targets of `config.start_pose`.
    start: Option<Joints<f64>>,
    /// The start pose once reached, for every later episode.
    start_cache: StartCache,
    observer: WalkObserver,
    odometry: Odometry,
    max_steps: u32,
    fall: FallDetection,
    space: BoxSpace,
    actions: Discrete,
    action_steps: usize,
    running: bool,
    steps: u32,
    next_seed: u64,
    sonar_start: f64,
    torso_start_x: f64,
    /// The inertial unit's yaw at the episode's start, radians.
    yaw_start: f64,
    /// The torso's height above the feet at the episode's start, metres.
    height_start: f64,
    /// The progress after the last step, in the measure of
    /// [`WalkTaskConfig::progress`].
    covered: f64,
    /// The shaping potential after the last step: the progress clamped to [0, goal].
    potential: f64,
    /// The action of the last step (None before the episode's first).
    last_action: Option<usize>,
    /// The gesture's waves so far, and the hand's `[up, out]` at the last reading, cm.
    waves: crate::Waves,
    hand: [f64; 2],
    /// States an episode may start from instead of StandInit ([`WalkEnv::set_start_bank`]),
    /// and the share of episodes that do.
    start_bank: Vec<Snapshot>,
    start_bank_share: f64,
    /// The inertial unit's yaw at the start of an episode begun from the bank, which
    /// the episode subtracts from every reading (0 otherwise): it sees its start as
    /// heading 0, as a walker started at another heading does
    /// (`gait_runs::walk::WalkerGait::set_heading_offset`).
    heading_offset: f64,
}

impl WalkEnv {
    /// A walk task on `world` with the poses of `library` as actions.
    pub fn new(
        world: World,
        library: &PoseLibrary,
        config: WalkTaskConfig,
        fall: FallDetection,
    ) -> Result<WalkEnv, TaskError> {
        let (action_steps, max_steps) = config.checked(world.config())?;
        let poses = library
            .pose
            .iter()
            .map(|p| p.targets(world.robot()))
            .collect::<Result<Vec<_>, _>>()?;
        if poses.is_empty() {
            return Err(TaskError::EmptyLibrary);
        }
        let start = config
            .check_against(library, world.robot())?
            .map(|k| poses[k]);
        let mask = config.action_mask(library)?;
        let observer =
            WalkObserver::new(world.robot(), &config, world.robot_weight_n(), poses.len());
        let space = observer.space(world.robot());
        let id = match config.observation {
            WalkObservation::Paper => EnvId::new("NaoWalk", 1),
            WalkObservation::Gait => EnvId::new("NaoWalkCourse", 1),
            WalkObservation::GaitAction => EnvId::new("NaoWalkCourseAction", 1),
        };
        let odometry = Odometry::about(config.odometry);
        let actions = Discrete::new(poses.len());
        Ok(WalkEnv {
            id,
            base_stiffness: world.config().servo_stiffness_scale,
            world,
            config,
            poses,
            mask,
            start,
            start_cache: StartCache::default(),
            observer,
            odometry,
            max_steps,
            fall,
            space,
            actions,
            action_steps,
            running: false,
            steps: 0,
            next_seed: 0,
            sonar_start: 0.0,
            torso_start_x: 0.0,
            yaw_start: 0.0,
            height_start: 0.0,
            covered: 0.0,
            potential: 0.0,
            last_action: None,
            waves: crate::Waves::default(),
            hand: [0.0; 2],
            start_bank: Vec::new(),
            start_bank_share: 0.0,
            heading_offset: 0.0,
        })
    }

    /// From the next reset on, a share `share` of the episodes (drawn from each
    /// reset's seed) starts from one of `bank`'s states, drawn alike, instead of
    /// StandInit (no start pose, no perturbation): where another activity left the
    /// robot, so that an activity learns to begin from there. Such an episode reads
    /// its heading from its start (the inertial unit's yaw less the start's) and
    /// measures its progress along it. The states are [`World::snapshot`]s of a world
    /// of the same robot and simulation. An empty bank, or a share of 0, starts every
    /// episode as before.
    pub fn set_start_bank(&mut self, bank: Vec<Snapshot>, share: f64) {
        self.start_bank = bank;
        self.start_bank_share = share.clamp(0.0, 1.0);
    }

    /// The sensors, the yaw read from the episode's start heading when it has one.
    fn sense(&mut self) -> Sensors {
        let mut s = self.world.sense();
        if self.heading_offset != 0.0 {
            s.imu.yaw = crate::wrap_rad(s.imu.yaw - self.heading_offset);
        }
        s
    }

    /// The simulated world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The settings.
    pub fn config(&self) -> &WalkTaskConfig {
        &self.config
    }

    /// A walk has deviated once the inertial unit's yaw leaves the limit, or its feet
    /// the course's ([`WalkTaskConfig::off_course_limit_m`]); a turn or a posture once
    /// a foot has drifted past its limit.
    fn deviated(&self, s: &Sensors, info: &WalkInfo) -> bool {
        if self.config.activity.in_place() {
            info.drift_m > self.config.drift_limit_m
        } else {
            s.imu.yaw.abs().to_degrees() > self.config.deviation_limit_deg
                || self
                    .config
                    .off_course_limit_m
                    .is_some_and(|limit| info.off_course_m.abs() > limit)
        }
    }

    fn observe(&self, s: &Sensors) -> Vec<f32> {
        let state = TaskState {
            hand_up_out_cm: self.hand,
            strokes: self.waves.strokes(),
            feet_moved_m: TaskState::feet_of(&self.odometry, self.heading_offset),
        };
        self.observer.observe_task(s, self.last_action, &state)
    }

    /// Reads the right hand of `s` into the gesture's waves (a gesture only).
    fn read_hand(&mut self, s: &Sensors) {
        if !self.config.activity.reads_hand() {
            return;
        }
        self.hand = right_hand_up_out_cm(&mut self.world, s);
        self.waves.update(self.hand);
    }

    /// Runs `steps` physics steps; with odometry, reads the sensors and updates it
    /// every 20 ms on the way (the stance may pass from foot to foot within an action).
    fn run(&mut self, steps: usize) -> Result<(), EnvError> {
        if self.config.distance_from != DistanceFrom::Odometry {
            return self.world.step_n(steps).map_err(|e| backend(&self.id, e));
        }
        let chunk = self.world.config().steps_near(CHECK_EVERY_S);
        let mut done = 0;
        while done < steps {
            let n = chunk.min(steps - done);
            self.world.step_n(n).map_err(|e| backend(&self.id, e))?;
            done += n;
            if done < steps {
                let s = self.sense();
                self.odometry.update(&mut self.world, &s);
            }
        }
        Ok(())
    }

    /// How far the episode has come and its goal ([`WalkTaskConfig::progress`] from
    /// this episode's start).
    pub fn progress(&self, info: &WalkInfo) -> (f64, f64) {
        self.config.progress(info, self.height_start)
    }

    /// The pose targets of each action.
    pub fn poses(&self) -> &[Joints<f64>] {
        &self.poses
    }

    /// Where the robot is by its own account, as `config.distance_from` says: the
    /// distance to the wall by the sonars (less is further), or minus the feet's
    /// odometry in the activity's direction. Odometry takes in `s`.
    fn position(&mut self, s: &Sensors) -> f64 {
        let chest = (s.sonar[0] + s.sonar[1]) / 2.0;
        match self.config.distance_from {
            DistanceFrom::Chest => chest,
            DistanceFrom::Feet => chest + self.world.sonar_lead_over_feet_m(s),
            DistanceFrom::Odometry => {
                self.odometry.update(&mut self.world, s);
                -self.config.activity.along(self.odometry.feet_moved_m())
            }
        }
    }

    fn info(&mut self, s: &Sensors) -> WalkInfo {
        let distance_m = self.sonar_start - self.position(s);
        let truth = self.world.ground_truth();
        let (drift_m, off_course_m) = match self.config.distance_from {
            DistanceFrom::Odometry => (
                self.odometry.feet_drift_m(),
                self.config
                    .activity
                    .across(self.odometry.feet_moved_m())
                    .unwrap_or(0.0),
            ),
            DistanceFrom::Chest | DistanceFrom::Feet => (0.0, 0.0),
        };
        let weight = self.world.robot_weight_n();
        WalkInfo {
            distance_m,
            truth_distance_m: truth.torso_pos[0] - self.torso_start_x,
            yaw_deg: s.imu.yaw.to_degrees(),
            turned_deg: wrap_deg((s.imu.yaw - self.yaw_start).to_degrees()),
            drift_m,
            off_course_m,
            torso_height_m: self.world.torso_over_feet_m(s),
            load: s.fsr.map(|f| f.total() / weight),
            strokes: self.waves.strokes(),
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

    type Space = Discrete;

    fn action_space(&self) -> &Discrete {
        &self.actions
    }

    fn action_mask(&self) -> ActionMask {
        self.mask.clone()
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f32>, EnvError> {
        let seed = seed.unwrap_or(self.next_seed);
        self.next_seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        if self.config.stiffness_spread_pct > 0.0 || !self.config.terrains.is_empty() {
            // Streams of their own; the servos' stiffness and the terrain are compiled
            // into the model, so an episode that changes them gets a world of its own.
            let mut sim = self.world.config().clone();
            if self.config.stiffness_spread_pct > 0.0 {
                let p = self.config.stiffness_spread_pct / 100.0;
                let draw = gait_env::derive_rng(seed, "episode stiffness").random_range(-p..=p);
                sim.servo_stiffness_scale = self.base_stiffness * (1.0 + draw);
            }
            if !self.config.terrains.is_empty() {
                let terrains = &self.config.terrains;
                let k =
                    gait_env::derive_rng(seed, "episode terrain").random_range(0..terrains.len());
                sim.terrain = terrains[k].with_bump_seed(gait_env::derive_seed(seed, "bumps"));
            }
            if &sim != self.world.config() {
                let robot = self.world.robot().clone();
                self.world = World::new(&robot, sim).map_err(|e| backend(&self.id, e))?;
                self.start_cache.clear();
            }
        }
        self.world.reset_with_seed(seed);
        self.heading_offset = 0.0;
        let mut bank = gait_env::derive_rng(seed, "start bank");
        if !self.start_bank.is_empty() && bank.random::<f64>() < self.start_bank_share {
            let k = bank.random_range(0..self.start_bank.len());
            self.world.restore(&self.start_bank[k]);
            self.world.reseed_noise(seed);
            // Exactly 0 would read as no offset; a start at exactly 0 needs none.
            self.heading_offset = self.world.sense().imu.yaw;
        } else {
            // A stream apart from the sensor noise, which the reset seed drives.
            let stream = gait_env::derive_seed(seed, "start perturbation");
            self.start_cache
                .start(
                    &mut self.world,
                    self.start.as_ref(),
                    self.config.start_perturbation_deg,
                    stream,
                    seed,
                )
                .map_err(|e| backend(&self.id, e))?;
        }
        self.running = true;
        self.steps = 0;
        self.last_action = None;
        self.odometry = Odometry::about(self.config.odometry);
        self.waves = crate::Waves::default();
        self.hand = [0.0; 2];
        let s = self.sense();
        self.read_hand(&s);
        self.sonar_start = self.position(&s);
        self.torso_start_x = self.world.ground_truth().torso_pos[0];
        self.yaw_start = s.imu.yaw;
        self.height_start = self.world.torso_over_feet_m(&s);
        self.potential = 0.0;
        self.covered = 0.0;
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
        if !self.mask.is_allowed(action) {
            return Err(EnvError::MaskedAction { action });
        }
        self.steps += 1;
        self.last_action = Some(action);
        self.config.send_pose(&mut self.world, &self.poses[action]);
        self.run(self.action_steps)?;
        let mut s = self.sense();
        self.read_hand(&s);
        let mut info = self.info(&s);
        let mut fell = self.fall.fallen(&s, info.truth_fell);
        let deviated = self.deviated(&s, &info);
        let (covered, goal_at) = self.config.progress(&info, self.height_start);
        let posture = self.config.activity.holds();
        let step_covered = covered - self.covered;
        self.covered = covered;
        let upright = |s: &Sensors, limit: f64| {
            s.imu.angle_x.abs().to_degrees() <= limit && s.imu.angle_y.abs().to_degrees() <= limit
        };
        let step_upright = self.config.goal_upright_deg.is_none_or(|l| upright(&s, l));
        // A posture (a gesture) is reached with both feet down, by the robot's own
        // account ([`WalkTaskConfig::posture_reached`]).
        let height_start = self.height_start;
        let reached = |config: &WalkTaskConfig, info: &WalkInfo| {
            if posture {
                config.posture_reached(info.torso_height_m, info.load, info.strokes)
            } else {
                config.progress(info, height_start).0 >= goal_at - 1e-9
            }
        };
        let mut goal = !fell && !deviated && reached(&self.config, &info);
        let covered_at = goal.then_some(info.sim_time_s);
        if goal && self.config.goal_hold_s > 0.0 {
            // Covered: hold the pose and check that the robot stays up (every 20 ms).
            let chunk = self.world.config().steps_near(CHECK_EVERY_S);
            let checks = (self.config.goal_hold_s / (chunk as f64 * self.world.config().timestep_s))
                .round() as usize;
            for _ in 0..checks.max(1) {
                self.run(chunk)?;
                s = self.sense();
                info = self.info(&s);
                if self.fall.fallen(&s, info.truth_fell) {
                    fell = true;
                    goal = false;
                    break;
                }
            }
        }
        if goal && let Some(limit) = self.config.goal_upright_deg {
            goal = upright(&s, limit) && reached(&self.config, &info);
        } else if goal && posture {
            // A posture is one that holds: still there, both feet down, after the hold.
            goal = reached(&self.config, &info);
        }
        info.covered_at_s = covered_at;
        let terminated = goal || fell || deviated;
        // A terminal state has potential 0, so the discounted shaping of an episode
        // that ends sums to minus the start's potential (0) and cannot change which
        // policy is best: a lunge that ends in a fall gives back what it was paid.
        let (progress_weight, per_unit) = self.config.progress_weight();
        let progress_units = match self.config.shaping {
            Shaping::Potential => {
                let potential = if terminated {
                    0.0
                } else {
                    covered.clamp(0.0, goal_at)
                };
                let discount = f64::from(self.config.progress_discount);
                let units = (discount * potential - self.potential) * per_unit;
                self.potential = potential;
                units
            }
            Shaping::Distance if step_upright => per_unit * step_covered,
            Shaping::Distance => 0.0,
        };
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
        if progress_weight > 0.0 {
            reward = reward.with("progress", progress_weight * progress_units as f32);
        }
        if c.reward_per_s != 0.0 {
            reward = reward.with("time", c.reward_per_s * c.action_time_s as f32);
        }
        // A turn's yaw is its progress, not a cost.
        if c.off_course_cost_per_m_s > 0.0 && !c.activity.in_place() {
            let cost =
                c.off_course_cost_per_m_s * info.off_course_m.abs() as f32 * c.action_time_s as f32;
            reward = reward.with("line", -cost);
        }
        if c.drift_cost_per_m_s > 0.0 && c.activity.in_place() {
            let cost = c.drift_cost_per_m_s * info.drift_m as f32 * c.action_time_s as f32;
            reward = reward.with("drift", -cost);
        }
        if c.yaw_cost_per_deg_s > 0.0 && !c.activity.turns() {
            let cost = c.yaw_cost_per_deg_s * info.yaw_deg.abs() as f32 * c.action_time_s as f32;
            reward = reward.with("heading", -cost);
        }
        let truncated = !terminated && self.steps >= self.max_steps;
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
