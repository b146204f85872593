//! The evaluation harness: trials of any gait, measured the same way.
//!
//! A [`Gait`] is anything that sets servo targets from the robot's own sensors once
//! per control tick: the ZMP baseline, a fixed pose sequence, a learned walker.
//! [`evaluate`] runs it for a number of trials from the standing state and measures,
//! with ground truth (the sonar reading beside it), what the paper measures: the time
//! to cover 8 cm, and the falls; plus the mean speed, the distance and the largest
//! yaw deviation.
//!
//! Distance is the forward displacement of the whole-body centre of mass along the
//! world x axis from where it was when the gait started: the CoM does not rock back
//! and forth with the torso pitch, so "8 cm covered" is not triggered by a lean.

use gait_learn::{derive_seed, derive_seed_indexed};
use gait_robot::RobotModel;
use gait_sim::{Odometry, SensorNoise, SimConfig, StancePoint, World};
use gait_tasks::Activity;
use gait_tasks::activity::{Goals, Measure};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::eval::replay::{self, Replay};
use crate::runner::error::{Result, ResultExt, RunError};

pub use crate::runner::gait::{ActivityGoal, Gait};

/// How trials measure an activity's goal.
impl ActivityGoal {
    /// `config` measuring this goal: its activity, distance, angle and drift limit
    /// (`keep_distance`: the distance `config` has, as one given on the command line).
    pub fn apply(&self, config: TrialConfig, keep_distance: bool) -> TrialConfig {
        TrialConfig {
            activity: self.activity,
            goal_distance_m: if keep_distance {
                config.goal_distance_m
            } else {
                self.goal_distance_m
            },
            goal_turn_deg: self.goal_turn_deg,
            drift_limit_m: self.drift_limit_m,
            off_course_limit_m: self.off_course_limit_m,
            odometry: self.odometry,
            sit_height_m: self.sit_height_m,
            stand_height_m: self.stand_height_m,
            hold_s: self.hold_s,
            ..config
        }
    }
}

/// How the trials are run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialConfig {
    /// Number of trials. Default 10 (the paper's Table 4).
    pub trials: usize,
    /// Length of a trial, seconds of simulated time. Default 5.0 (Table 4).
    pub seconds: f64,
    /// Distance whose covering time is measured, metres. Default 0.08 (the paper).
    pub goal_distance_m: f64,
    /// Torso yaw deviation that counts as leaving the straight line, degrees. Default
    /// 10 (the paper's deviation flag of level 2).
    pub deviation_limit_deg: f64,
    /// Root seed; trial k uses `derive_seed_indexed(seed, "trial", k)`.
    pub seed: u64,
    /// Largest random offset of each joint's servo target, degrees, held for
    /// [`PERTURB_SETTLE_S`] before the gait starts. Default 0: the exact standing state.
    pub start_perturbation_deg: f64,
    /// Sensor noise of the trials (replaces the simulation config's).
    pub noise: SensorNoise,
    /// Each trial's servos get a stiffness drawn uniformly within this many percent of
    /// the model's (`SimConfig::servo_stiffness_scale`), from the trial's seed.
    /// Default 0: the model as written.
    #[serde(default)]
    pub stiffness_spread_pct: f64,
    /// A trial ends once the centre of mass has covered the goal distance (a course
    /// that ends there), instead of running all `seconds`. Default false.
    #[serde(default)]
    pub stop_at_goal: bool,
    /// If above 0, each trial pushes the torso once with this impulse, newton-seconds
    /// (over [`PUSH_DURATION_S`]), at a time drawn uniformly from [`PUSH_EARLIEST_S`]
    /// to a second before the trial's end, forward, backward, left or right (drawn),
    /// all from the trial's seed. Default 0: no push.
    #[serde(default)]
    pub push_n_s: f64,
    /// What a trial asks of the gait (ground truth measures it): a walk covers
    /// `goal_distance_m` in its direction, a turn in place turns `goal_turn_deg` its
    /// way with neither foot moving more than `drift_limit_m` over the floor before
    /// (beyond it, the trial has left its limit). Default walking forward.
    #[serde(default)]
    pub activity: Activity,
    /// The angle a turn's trial must turn, degrees. Default 90.
    #[serde(default = "ninety")]
    pub goal_turn_deg: f64,
    /// How far a foot may move over the floor in a turn's (or a posture's) trial,
    /// metres. Default 0.10.
    #[serde(default = "ten_cm")]
    pub drift_limit_m: f64,
    /// If set, a walk's (a side step's) trial reaches its goal only with the feet's
    /// midpoint (ground truth) kept within this many metres of the walk's line until
    /// then; beyond it, the trial has left its limit. None (the paper's trials, the
    /// default): the yaw alone limits a walk.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub off_course_limit_m: Option<f64>,
    /// The point of the stance foot the trials' odometry (`odometry_distance_m`,
    /// `odometry_error_m`) takes to stand still: the ankle (the default) or, for an
    /// activity that reads it so, the centre of pressure.
    #[serde(default, skip_serializing_if = "StancePoint::is_ankle")]
    pub odometry: StancePoint,
    /// A sitting-down trial reaches its goal once the torso is this high above the
    /// lower foot or lower, metres (ground truth: the torso origin over the lower ankle
    /// frame). Default 0.21.
    #[serde(default = "sit_height")]
    pub sit_height_m: f64,
    /// A standing-up trial reaches its goal once the torso is this high or higher,
    /// metres. Default 0.26.
    #[serde(default = "stand_height")]
    pub stand_height_m: f64,
    /// A posture's (a gesture's) trial reaches its goal once its height (its strokes)
    /// has held, both feet down (each carrying [`gait_tasks::BOTH_FEET_LOAD`] of m·g)
    /// and within the drift limit, this long without a break; its time to the goal is
    /// when the hold ends, seconds. Default 1.
    #[serde(default = "one")]
    pub hold_s: f64,
    /// If set, each trial's physics is drawn as a training episode's of the walk by
    /// continuous control draws it (servos, masses, ground friction, joints, the
    /// physics step, the contacts: [`gait_tasks::joint_walk::JointWalkRandomisation::drawn_physics`]),
    /// from a stream of the trial's seed; a drawn friction replaces the terrain's.
    /// Default none: the preset's physics.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub physics: Option<gait_tasks::joint_walk::JointWalkRandomisation>,
}

fn sit_height() -> f64 {
    0.21
}

fn stand_height() -> f64 {
    0.26
}

fn ninety() -> f64 {
    90.0
}

fn ten_cm() -> f64 {
    0.10
}

/// How long the perturbed start posture is held before the gait starts, seconds.
pub const PERTURB_SETTLE_S: f64 = gait_tasks::START_SETTLE_S;

/// How long a trial's push lasts, seconds: a shove, not a steady wind.
pub const PUSH_DURATION_S: f64 = 0.1;

/// The earliest a trial's push comes after the gait starts, seconds.
pub const PUSH_EARLIEST_S: f64 = 1.0;

/// The directions a trial's push is drawn from, with their names: forward, backward,
/// left, right of the start's heading (the world's x and y).
pub const PUSH_DIRECTIONS: [(&str, [f64; 2]); 4] = [
    ("forward", [1.0, 0.0]),
    ("backward", [-1.0, 0.0]),
    ("left", [0.0, 1.0]),
    ("right", [0.0, -1.0]),
];

impl Default for TrialConfig {
    fn default() -> Self {
        TrialConfig {
            trials: 10,
            seconds: 5.0,
            goal_distance_m: 0.08,
            deviation_limit_deg: 10.0,
            seed: 0,
            start_perturbation_deg: 0.0,
            noise: SensorNoise::default(),
            stiffness_spread_pct: 0.0,
            stop_at_goal: false,
            push_n_s: 0.0,
            activity: Activity::default(),
            goal_turn_deg: ninety(),
            drift_limit_m: ten_cm(),
            off_course_limit_m: None,
            odometry: StancePoint::Ankle,
            sit_height_m: sit_height(),
            stand_height_m: stand_height(),
            hold_s: one(),
            physics: None,
        }
    }
}

impl TrialConfig {
    /// The goals its activity reads.
    pub fn goals(&self) -> Goals {
        Goals {
            distance_m: self.goal_distance_m,
            turn_deg: self.goal_turn_deg,
            sit_height_m: self.sit_height_m,
            stand_height_m: self.stand_height_m,
        }
    }

    /// Checks every field once; the error names the field and the value.
    pub fn validate(&self) -> Result<()> {
        if self.trials == 0 || self.trials > 10_000 {
            return Err(RunError::invalid(
                "trials",
                self.trials,
                "give 1 to 10000 trials",
            ));
        }
        if !(self.seconds.is_finite() && self.seconds > 0.0 && self.seconds <= 3600.0) {
            return Err(RunError::invalid(
                "seconds",
                self.seconds,
                "a trial lasts (0, 3600] s",
            ));
        }
        if !(self.goal_distance_m.is_finite() && self.goal_distance_m > 0.0) {
            return Err(RunError::invalid(
                "goal_distance_m",
                self.goal_distance_m,
                "must be a positive distance",
            ));
        }
        if !(self.goal_turn_deg.is_finite()
            && self.goal_turn_deg > 0.0
            && self.goal_turn_deg <= 180.0)
        {
            return Err(RunError::invalid(
                "goal_turn_deg",
                self.goal_turn_deg,
                "must be in (0, 180] degrees",
            ));
        }
        if !(self.drift_limit_m.is_finite() && self.drift_limit_m > 0.0) {
            return Err(RunError::invalid(
                "drift_limit_m",
                self.drift_limit_m,
                "must be a positive distance",
            ));
        }
        if let Some(limit) = self.off_course_limit_m
            && !(limit.is_finite() && limit > 0.0)
        {
            return Err(RunError::invalid(
                "off_course_limit_m",
                limit,
                "must be a positive distance",
            ));
        }
        for (field, v) in [
            ("sit_height_m", self.sit_height_m),
            ("stand_height_m", self.stand_height_m),
        ] {
            if !(v > 0.0 && v <= 2.0) {
                return Err(RunError::invalid(field, v, "must be in (0, 2] m"));
            }
        }
        if !(self.hold_s >= 0.0 && self.hold_s <= 60.0) {
            return Err(RunError::invalid(
                "hold_s",
                self.hold_s,
                "must be in [0, 60] s",
            ));
        }
        if !(self.deviation_limit_deg > 0.0 && self.deviation_limit_deg <= 180.0) {
            return Err(RunError::invalid(
                "deviation_limit_deg",
                self.deviation_limit_deg,
                "must be in (0, 180]",
            ));
        }
        let p = self.stiffness_spread_pct;
        if !(p.is_finite() && (0.0..=50.0).contains(&p)) {
            return Err(RunError::invalid(
                "stiffness_spread_pct",
                p,
                "must be in [0, 50] percent",
            ));
        }
        if !(self.push_n_s.is_finite() && (0.0..=50.0).contains(&self.push_n_s)) {
            return Err(RunError::invalid(
                "push_n_s",
                self.push_n_s,
                "must be in [0, 50] N·s",
            ));
        }
        if !(self.start_perturbation_deg >= 0.0 && self.start_perturbation_deg <= 20.0) {
            return Err(RunError::invalid(
                "start_perturbation_deg",
                self.start_perturbation_deg,
                "must be in [0, 20]",
            ));
        }
        Ok(())
    }
}

/// What one trial measured (ground truth unless named `sonar`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialResult {
    /// Trial number, from 0.
    pub trial: usize,
    /// Seed of the trial (noise and perturbation).
    pub seed: u64,
    /// Time from the gait's start until the CoM had moved `goal_distance_m` in the
    /// activity's direction (forward), or a turn had turned its angle within its
    /// drift, seconds; `None` if it never did.
    pub time_to_goal_s: Option<f64>,
    /// CoM displacement at the end of the trial in the activity's direction (forward,
    /// and forward for a turn), metres.
    pub distance_m: f64,
    /// `distance_m` over the trial's simulated duration, cm/s.
    pub mean_speed_cm_s: f64,
    /// Simulated duration of the trial (shorter if it fell), seconds.
    pub duration_s: f64,
    /// Whether the robot fell.
    pub fell: bool,
    /// Time of the fall from the gait's start, seconds.
    pub fall_time_s: Option<f64>,
    /// Largest absolute torso yaw from the start heading, degrees.
    pub max_yaw_deg: f64,
    /// Whether that yaw went past `deviation_limit_deg` or the feet past
    /// `off_course_limit_m` (a walk), or a foot moved past `drift_limit_m` before the
    /// turn was done (a turn).
    pub left_deviation_limit: bool,
    /// The torso's yaw at the end from the start heading, degrees in (-180, 180],
    /// left positive.
    #[serde(default)]
    pub turned_deg: f64,
    /// The farthest either foot moved over the floor from where it stood, until the
    /// goal or the end, metres.
    #[serde(default)]
    pub max_drift_m: f64,
    /// Sideways CoM displacement at the end, metres (left positive).
    pub lateral_m: f64,
    /// The farthest the feet's midpoint strayed from the walk's line (either side),
    /// until the goal or the end, metres ([`Activity::across`]); None in place and in
    /// reports written before it was measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub off_course_m: Option<f64>,
    /// How far the robot's own estimate of where its feet's midpoint stands (odometry)
    /// is from where it stands at the end, metres, horizontal; None in reports written
    /// before it was measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub odometry_error_m: Option<f64>,
    /// The torso origin's height above the lower foot's ankle frame at the end, metres
    /// (a posture's measure).
    #[serde(default)]
    pub torso_height_m: f64,
    /// The hello gesture's strokes by ground truth (0 for any other activity).
    #[serde(default)]
    pub strokes: usize,
    /// Decrease of the sonar distance (mean of both) from start to end, metres;
    /// `None` when either reading had no echo or sat at a range limit.
    pub sonar_distance_m: Option<f64>,
    /// The robot's own estimate of its forward torso displacement, metres
    /// ([`gait_sim::Odometry`]: stance-foot kinematics from the encoders, the force
    /// sensors and the inertial unit); 0 in reports written before it was measured.
    #[serde(default)]
    pub odometry_distance_m: f64,
    /// Positive mechanical work of the joints over the trial, joules.
    #[serde(default)]
    pub work_j: f64,
    /// Cost of transport: `work_j` over m·g·`distance_m` (dimensionless); `None` when
    /// the trial moved less than [`MIN_TRANSPORT_M`] forward.
    #[serde(default)]
    pub cost_of_transport: Option<f64>,
    /// The factor on the servos' stiffness in this trial (1: the model's).
    #[serde(default = "one")]
    pub servo_stiffness_scale: f64,
    /// The trial's push, if it had one.
    #[serde(default)]
    pub push: Option<PushRecord>,
    /// The ids of the library poses the gait commanded, in order, one an action (a
    /// learned walker's: which poses it chose from this start); empty for other gaits.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub poses: Vec<u8>,
    /// The velocity achieved, for a gait that follows a command
    /// ([`Gait::command`]); None for the others.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<TrialVelocity>,
}

/// The velocity a trial achieved, in the robot's frame (ground truth): the centre
/// of mass's displacement each tick turned into the torso's heading at the tick,
/// and the torso's yaw turned (unwrapped), summed from [`VELOCITY_SETTLE_S`] after
/// the gait's start (the walk gathering pace) to the trial's end, over that time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrialVelocity {
    /// The command the gait followed: forward m/s, leftward m/s, turning rad/s.
    pub command: [f64; 3],
    /// Forward, m/s.
    pub vx_m_s: f64,
    /// Leftward, m/s.
    pub vy_m_s: f64,
    /// Turning left, rad/s.
    pub yaw_rate_rad_s: f64,
    /// The seconds the means are over (0 when the trial ended before
    /// [`VELOCITY_SETTLE_S`]; the means are 0 then).
    pub over_s: f64,
    /// The torso's yaw turned over the whole trial, unwrapped, degrees (left +).
    pub turned_total_deg: f64,
    /// How far the centre of mass ended from where it started, horizontal, metres.
    pub displacement_m: f64,
}

/// The seconds from a trial's start before [`TrialVelocity`] is measured.
pub const VELOCITY_SETTLE_S: f64 = 1.0;

/// Sums a [`TrialVelocity`] tick by tick.
struct VelocityMeter {
    command: [f64; 3],
    sum: [f64; 3],
    over_s: f64,
    turned_rad: f64,
}

impl VelocityMeter {
    fn new(command: [f64; 3]) -> Self {
        VelocityMeter {
            command,
            sum: [0.0; 3],
            over_s: 0.0,
            turned_rad: 0.0,
        }
    }

    /// A tick of `dt` seconds ending at `t`, from `before` to `after`.
    fn tick(
        &mut self,
        before: &gait_sim::GroundTruth,
        after: &gait_sim::GroundTruth,
        t: f64,
        dt: f64,
    ) {
        let turn = wrap(after.yaw - before.yaw);
        self.turned_rad += turn;
        if t < VELOCITY_SETTLE_S + dt / 2.0 {
            return;
        }
        let (dx, dy) = (after.com[0] - before.com[0], after.com[1] - before.com[1]);
        let (s, c) = (before.yaw + turn / 2.0).sin_cos();
        self.sum[0] += c * dx + s * dy;
        self.sum[1] += -s * dx + c * dy;
        self.sum[2] += turn;
        self.over_s += dt;
    }

    fn finish(&self, start: &gait_sim::GroundTruth, end: &gait_sim::GroundTruth) -> TrialVelocity {
        let per_s = |v: f64| {
            if self.over_s > 0.0 {
                v / self.over_s
            } else {
                0.0
            }
        };
        TrialVelocity {
            command: self.command,
            vx_m_s: per_s(self.sum[0]),
            vy_m_s: per_s(self.sum[1]),
            yaw_rate_rad_s: per_s(self.sum[2]),
            over_s: self.over_s,
            turned_total_deg: self.turned_rad.to_degrees(),
            displacement_m: (end.com[0] - start.com[0]).hypot(end.com[1] - start.com[1]),
        }
    }
}

/// When and where a trial pushed the torso.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PushRecord {
    /// When, seconds from the gait's start.
    pub at_s: f64,
    /// Which way: `forward`, `backward`, `left` or `right`.
    pub direction: String,
    /// The impulse, newton-seconds.
    pub impulse_n_s: f64,
}

fn one() -> f64 {
    1.0
}

/// The trials summarised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalSummary {
    /// Number of trials.
    pub trials: usize,
    /// Trials that covered the goal distance.
    pub reached_goal: usize,
    /// Mean time to the goal over the trials that reached it, seconds.
    pub mean_time_to_goal_s: Option<f64>,
    /// Median of the same, seconds.
    pub median_time_to_goal_s: Option<f64>,
    /// The goal distance over the mean time to it, cm/s (the paper's speed).
    pub goal_speed_cm_s: Option<f64>,
    /// Mean of the trials' mean speeds, cm/s.
    pub mean_speed_cm_s: f64,
    /// Mean distance, metres.
    pub mean_distance_m: f64,
    /// Trials that ended in a fall.
    pub falls: usize,
    /// Trials whose yaw left the deviation limit.
    pub deviations: usize,
    /// Largest yaw deviation over all trials, degrees.
    pub max_yaw_deg: f64,
    /// Mean cost of transport over the trials that have one (dimensionless).
    #[serde(default)]
    pub cost_of_transport: Option<f64>,
    /// Mean of the trials' final yaw from the start heading, degrees (left positive):
    /// a turn's angle turned.
    #[serde(default)]
    pub mean_turned_deg: f64,
    /// The largest foot drift over the trials, metres (a turn's drift).
    #[serde(default)]
    pub max_drift_m: f64,
    /// The farthest the feet strayed from a walk's line over the trials, metres; None
    /// in place.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_off_course_m: Option<f64>,
    /// Mean of the trials' odometry errors at the end, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean_odometry_error_m: Option<f64>,
    /// A turn's angle over the mean time to it, degrees a second (None for a walk).
    #[serde(default)]
    pub turn_rate_deg_s: Option<f64>,
    /// Mean of the trials' final torso height above the lower foot, metres (a
    /// posture's measure).
    #[serde(default)]
    pub mean_torso_height_m: f64,
    /// Mean of the trials' strokes of a wave (the hello gesture's measure).
    #[serde(default)]
    pub mean_strokes: f64,
}

/// A whole evaluation: what was run, each trial, the summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalReport {
    /// The gait's name.
    pub gait: String,
    /// The trial settings.
    pub config: TrialConfig,
    /// Where the wall (the sonars' obstacle) stood, metres ahead of the start (absent
    /// in reports written before it was recorded).
    #[serde(default)]
    pub wall_distance_m: Option<f64>,
    /// The terrain the trials walked on (absent in reports written before terrains).
    #[serde(default)]
    pub terrain: Option<gait_sim::Terrain>,
    /// One row per trial.
    pub rows: Vec<TrialResult>,
    /// The summary.
    pub summary: EvalSummary,
}

/// Runs `config.trials` trials of `gait` and measures them. `progress` is called
/// after each trial. Trials stop early on a fall.
pub fn evaluate(
    gait: &mut dyn Gait,
    robot: &RobotModel,
    sim: &SimConfig,
    config: &TrialConfig,
    progress: &mut dyn FnMut(&TrialResult),
) -> Result<EvalReport> {
    Ok(run_trials(gait, robot, sim, config, false, progress)?.0)
}

/// [`evaluate`], with trial 0 recorded for a 3D replay (one frame every
/// [`replay::FRAME_S`]): the replay of a run shows one of the trials it reports.
pub fn evaluate_recorded(
    gait: &mut dyn Gait,
    robot: &RobotModel,
    sim: &SimConfig,
    config: &TrialConfig,
    progress: &mut dyn FnMut(&TrialResult),
) -> Result<(EvalReport, Replay)> {
    let (report, replay) = run_trials(gait, robot, sim, config, true, progress)?;
    Ok((report, replay.expect("trial 0 is recorded")))
}

/// Runs the first trial of `config` (the same as [`evaluate`]'s first) and records it
/// for a 3D replay.
pub fn record_trial(
    gait: &mut dyn Gait,
    robot: &RobotModel,
    sim: &SimConfig,
    config: &TrialConfig,
) -> Result<(TrialResult, Replay)> {
    let one = TrialConfig {
        trials: 1,
        ..config.clone()
    };
    let (report, replay) = evaluate_recorded(gait, robot, sim, &one, &mut |_| {})?;
    let row = report.rows.into_iter().next().expect("one trial");
    Ok((row, replay))
}

/// The trials of [`evaluate`], trial 0 recorded when `record` is set.
fn run_trials(
    gait: &mut dyn Gait,
    robot: &RobotModel,
    sim: &SimConfig,
    config: &TrialConfig,
    record: bool,
    progress: &mut dyn FnMut(&TrialResult),
) -> Result<(EvalReport, Option<Replay>)> {
    config.validate()?;
    let sim = SimConfig {
        noise: config.noise,
        ..sim.clone()
    };
    let (control_dt_s, name) = (gait.control_dt_s(), gait.name());
    let steps_of = |sim: &SimConfig| {
        sim.steps_per(control_dt_s, "control_dt_s")
            .with_context(|| format!("gait {name}"))
    };
    let steps = steps_of(&sim)?;
    if let Some(r) = &config.physics {
        r.validate(control_dt_s, &sim)
            .map_err(RunError::from)
            .context("--randomise")?;
    }
    let build = |sim: SimConfig| World::new(robot, sim).context("building the simulated world");
    // One world for every trial, unless each trial draws servos of its own; the
    // shared one reaches a start pose once.
    let mut shared = None;
    let mut shared_start = gait_tasks::StartCache::default();
    let mut rows = Vec::with_capacity(config.trials);
    let mut replay = None;
    for k in 0..config.trials {
        let seed = derive_seed_indexed(config.seed, "trial", k as u64);
        let mut own;
        let mut own_start = gait_tasks::StartCache::default();
        let (world, start, steps) = if let Some(sim) = trial_sim(&sim, config, seed) {
            let steps = steps_of(&sim)?;
            own = build(sim)?;
            (&mut own, &mut own_start, steps)
        } else {
            let world = match &mut shared {
                Some(w) => w,
                none => none.insert(build(sim.clone())?),
            };
            (world, &mut shared_start, steps)
        };
        let row = if record && k == 0 {
            let mut r = Replay::new(&gait.name(), world);
            if let Some(target) = gait.pose_target() {
                r.set_target(world, &target);
            }
            let row = run_trial(gait, world, start, config, steps, k, seed, &mut |w, t| {
                r.record(w, t)
            });
            replay = Some(r);
            row
        } else {
            run_trial(gait, world, start, config, steps, k, seed, &mut |_, _| {})
        }
        .with_context(|| format!("trial {k} of {}", gait.name()))?;
        if let Some(r) = replay.as_mut().filter(|_| k == 0) {
            r.summary = replay_summary(&row, config);
        }
        progress(&row);
        rows.push(row);
    }
    let summary = summarise_activity(&rows, config);
    let report = EvalReport {
        gait: gait.name(),
        config: config.clone(),
        wall_distance_m: Some(sim.wall_distance_m),
        terrain: Some(sim.terrain.clone()),
        rows,
        summary,
    };
    Ok((report, replay))
}

/// The simulation of a trial that needs a world of its own, from its `seed`: physics
/// drawn of its own (`physics`), servos of its own stiffness (`stiffness_spread_pct`,
/// on top), bumps of their own ([`reseeded_terrain`]). None when every trial can
/// share one world.
fn trial_sim(sim: &SimConfig, config: &TrialConfig, seed: u64) -> Option<SimConfig> {
    let own_bumps = matches!(sim.terrain.surface, gait_sim::Surface::Bumps { .. });
    let drawn =
        (config.physics.as_ref()).map(|r| r.drawn_physics(sim, derive_seed(seed, "trial physics")));
    let own = drawn.is_some() || config.stiffness_spread_pct > 0.0 || own_bumps;
    own.then(|| {
        let sim = drawn.unwrap_or_else(|| sim.clone());
        SimConfig {
            servo_stiffness_scale: if config.stiffness_spread_pct > 0.0 {
                drawn_stiffness(sim.servo_stiffness_scale, config.stiffness_spread_pct, seed)
            } else {
                sim.servo_stiffness_scale
            },
            terrain: reseeded_terrain(&sim.terrain, seed),
            ..sim
        }
    })
}

/// `terrain` with its bumps drawn from a stream of `seed` of their own (each trial and
/// each training episode walks its own uneven floor); any other terrain as it is.
pub fn reseeded_terrain(terrain: &gait_sim::Terrain, seed: u64) -> gait_sim::Terrain {
    terrain.with_bump_seed(derive_seed(seed, "bumps"))
}

/// A trial's servo stiffness: `base` times a factor drawn uniformly within
/// `spread_pct` percent of 1 from a stream of the trial's `seed` of its own.
pub fn drawn_stiffness(base: f64, spread_pct: f64, seed: u64) -> f64 {
    let p = spread_pct / 100.0;
    base * (1.0 + gait_env::derive_rng(seed, "stiffness").random_range(-p..=p))
}

/// The line a replay page shows of its trial.
fn replay_summary(row: &TrialResult, config: &TrialConfig) -> String {
    let goal_distance_m = config.goal_distance_m;
    match (row.time_to_goal_s, row.fall_time_s) {
        (_, Some(t)) => format!("fell at {t:.2} s"),
        (reached, None) => match config.activity.measure() {
            Measure::Strokes => format!(
                "{}{} strokes of a wave in {:.1} s, the feet within {:.1} cm, no fall",
                reached.map_or(String::new(), |t| format!(
                    "{} in {t:.2} s; ",
                    config.activity
                )),
                row.strokes,
                row.duration_s,
                100.0 * row.max_drift_m
            ),
            Measure::Height { .. } => format!(
                "{}the torso {:.1} cm above the feet after {:.1} s, the feet within {:.1} cm, no fall",
                reached.map_or(String::new(), |t| format!("held in {t:.2} s; ")),
                100.0 * row.torso_height_m,
                row.duration_s,
                100.0 * row.max_drift_m
            ),
            Measure::Angle => format!(
                "{}turned {:.0}° in {:.1} s, the feet within {:.1} cm, no fall",
                reached.map_or(String::new(), |t| format!(
                    "{:.0}° in {t:.2} s; ",
                    config.goal_turn_deg
                )),
                row.turned_deg,
                row.duration_s,
                100.0 * row.max_drift_m
            ),
            Measure::Distance => match reached {
                Some(t) => format!(
                    "{:.0} cm in {t:.2} s, {:.1} cm in {:.1} s, no fall",
                    100.0 * goal_distance_m,
                    100.0 * row.distance_m,
                    row.duration_s
                ),
                None => format!(
                    "{:.1} cm in {:.1} s, no fall",
                    100.0 * row.distance_m,
                    row.duration_s
                ),
            },
        },
    }
}

/// One trial; `on_frame` sees the world every [`replay::FRAME_S`] of simulated time
/// (and at the end of each control tick), with the trial's time. `start` is `world`'s
/// way to the gait's start pose, kept from trial to trial.
#[allow(clippy::too_many_arguments)]
fn run_trial(
    gait: &mut dyn Gait,
    world: &mut World,
    start: &mut gait_tasks::StartCache,
    config: &TrialConfig,
    steps: usize,
    trial: usize,
    seed: u64,
    on_frame: &mut dyn FnMut(&World, f64),
) -> Result<TrialResult> {
    world.reset_with_seed(seed);
    // A stream of its own, apart from the sensor noise the trial seed also drives.
    let stream = derive_seed(seed, "start perturbation");
    let posture = gait.start_posture();
    start.start(
        world,
        posture.as_ref(),
        config.start_perturbation_deg,
        stream,
        seed,
    )?;
    let start = world.ground_truth();
    let first = world.sense();
    let sonar0 = first.sonar;
    let mut odometry = Odometry::about(config.odometry);
    odometry.update(world, &first);
    // Odometry reads the sensors every 20 ms, as the walk task's does: a walker's
    // action may hold for several of the robot's steps. The readings between ticks have
    // noise of their own stream, so the gait's readings are what they are without them.
    let odometry_steps = world.config().steps_near(gait_tasks::CHECK_EVERY_S);
    let mut aside = gait_env::derive_rng(seed, "odometry readings");
    let work0 = world.positive_work_j();
    let push = (config.push_n_s > 0.0).then(|| {
        let mut rng = gait_env::derive_rng(seed, "push");
        let latest = (config.seconds - 1.0).max(PUSH_EARLIEST_S);
        let at_s = rng.random_range(PUSH_EARLIEST_S..=latest);
        let (direction, d) = PUSH_DIRECTIONS[rng.random_range(0..PUSH_DIRECTIONS.len())];
        let j = config.push_n_s;
        (
            gait_sim::Push {
                start_s: world.time() + at_s,
                duration_s: PUSH_DURATION_S,
                impulse_n_s: [j * d[0], j * d[1], 0.0],
            },
            PushRecord {
                at_s,
                direction: direction.to_owned(),
                impulse_n_s: j,
            },
        )
    });
    if let Some((p, _)) = &push {
        world.schedule_push(*p)?;
    }
    gait.start(world)?;
    let dt = steps as f64 * world.config().timestep_s;
    let ticks = (config.seconds / dt).round().max(1.0) as usize;
    let limit = config.deviation_limit_deg;
    let (mut time_to_goal, mut fall_time, mut max_yaw) = (None, None, 0.0_f64);
    let mut max_drift = 0.0_f64;
    let drift = |t: &gait_sim::GroundTruth| {
        (0..2)
            .map(|f| {
                let (now, then) = (t.foot_pos[f], start.foot_pos[f]);
                (now[0] - then[0]).hypot(now[1] - then[1])
            })
            .fold(0.0, f64::max)
    };
    let moved = |t: &gait_sim::GroundTruth| {
        config
            .activity
            .along([t.com[0] - start.com[0], t.com[1] - start.com[1]])
    };
    // The feet's midpoint since the start, `[x, y]`, and how far it strays from a
    // walk's line.
    let feet_moved = |t: &gait_sim::GroundTruth| {
        [0, 1].map(|k| {
            (t.foot_pos[0][k] + t.foot_pos[1][k] - start.foot_pos[0][k] - start.foot_pos[1][k])
                / 2.0
        })
    };
    let mut off_course = config.activity.direction().map(|_| 0.0_f64);
    let off_course_limit = config.off_course_limit_m.unwrap_or(f64::INFINITY);
    // A posture's height by ground truth, and whether both feet carry their share.
    let weight = world.robot_weight_n();
    let height =
        |t: &gait_sim::GroundTruth| t.torso_pos[2] - t.foot_pos[0][2].min(t.foot_pos[1][2]);
    let both_down = |t: &gait_sim::GroundTruth| {
        t.foot_cop
            .iter()
            .all(|c| c.is_some_and(|(_, f)| f >= gait_tasks::BOTH_FEET_LOAD * weight))
    };
    let mut held_since: Option<f64> = None;
    let goals = config.goals();
    // A gesture's waves by ground truth: the right hand relative to the torso, in the
    // torso's heading frame, at each tick.
    let mut waves = gait_tasks::Waves::default();
    let right_hand = |w: &World, t: &gait_sim::GroundTruth| {
        w.hands_truth().map(|[_, right]| {
            gait_tasks::hand_up_out_cm(
                gait_tasks::heading_cm(right, t.yaw),
                gait_tasks::Side::Right,
            )
        })
    };
    let mut truth = start;
    let mut velocity = gait.command().map(VelocityMeter::new);
    // Time counted in ticks and rounded to the nanosecond: a sum of float steps would
    // print 1.2560000000000011 s.
    let at = |k: usize| (k as f64 * dt * 1e9).round() / 1e9;
    let timestep = world.config().timestep_s;
    let frame_steps = ((replay::FRAME_S / timestep).round() as usize).max(1);
    on_frame(world, 0.0);
    let mut done = 0;
    for k in 1..=ticks {
        done = k;
        let sensors = world.sense();
        odometry.update(world, &sensors);
        gait.tick(world, &sensors)?;
        // In chunks that end on the frame grid of the whole trial: the same physics as
        // one `step_n(steps)`.
        let mut stepped = 0;
        while stepped < steps {
            let global = (k - 1) * steps + stepped;
            let n = (frame_steps - global % frame_steps)
                .min(odometry_steps - stepped % odometry_steps)
                .min(steps - stepped);
            world.step_n(n)?;
            stepped += n;
            on_frame(world, ((k - 1) * steps + stepped) as f64 * timestep);
            if stepped % odometry_steps == 0 && stepped < steps {
                let reading = world.sense_aside(&mut aside);
                odometry.update(world, &reading);
                gait.between_ticks(world, &reading)?;
            }
        }
        let before = truth;
        truth = world.ground_truth();
        let t = at(k);
        if let Some(v) = velocity.as_mut() {
            v.tick(&before, &truth, t, dt);
        }
        let yaw = wrap(truth.yaw - start.yaw).to_degrees().abs();
        max_yaw = max_yaw.max(yaw);
        if time_to_goal.is_none() {
            max_drift = max_drift.max(drift(&truth));
            if let (Some(o), Some(a)) = (
                off_course.as_mut(),
                config.activity.across(feet_moved(&truth)),
            ) {
                *o = o.max(a.abs());
            }
        }
        if config.activity.reads_hand()
            && let Some(hand) = right_hand(world, &truth)
        {
            waves.update(hand);
        }
        let now = gait_tasks::activity::Reading {
            distance_m: moved(&truth),
            turned_deg: wrap(truth.yaw - start.yaw).to_degrees(),
            torso_height_m: height(&truth),
            strokes: waves.strokes(),
        };
        let kind = config.activity.kind();
        let reached = if kind.holds() {
            // A posture's height or a gesture's strokes, with both feet down and in
            // place, held.
            let there = kind.at_goal(&goals, &now)
                && both_down(&truth)
                && max_drift <= config.drift_limit_m;
            // The hold starts at the first tick that is there.
            held_since = if there { held_since.or(Some(t)) } else { None };
            held_since.is_some_and(|since| t - since >= config.hold_s - 1e-9)
        } else {
            let (done, goal) = kind.progress(&goals, &now, 0.0);
            done >= goal
                && if config.activity.in_place() {
                    max_drift <= config.drift_limit_m
                } else {
                    off_course.is_none_or(|o| o <= off_course_limit)
                }
        };
        if time_to_goal.is_none() && reached {
            time_to_goal = Some(t);
            if config.stop_at_goal {
                break;
            }
        }
        if truth.fell {
            fall_time = Some(t);
            break;
        }
    }
    let duration_s = at(done);
    let distance_m = moved(&truth);
    let left_deviation_limit = if config.activity.in_place() {
        max_drift > config.drift_limit_m
    } else {
        max_yaw > limit || off_course.is_some_and(|o| o > off_course_limit)
    };
    let last = world.sense();
    odometry.update(world, &last);
    let (estimate, feet) = (odometry.feet_moved_m(), feet_moved(&truth));
    let work_j = world.positive_work_j() - work0;
    let m_g = world.robot_weight_n();
    Ok(TrialResult {
        trial,
        seed,
        time_to_goal_s: time_to_goal,
        distance_m,
        mean_speed_cm_s: 100.0 * distance_m / duration_s,
        duration_s,
        fell: fall_time.is_some(),
        fall_time_s: fall_time,
        max_yaw_deg: max_yaw,
        left_deviation_limit,
        turned_deg: wrap(truth.yaw - start.yaw).to_degrees(),
        max_drift_m: max_drift,
        lateral_m: truth.com[1] - start.com[1],
        off_course_m: off_course,
        odometry_error_m: Some((estimate[0] - feet[0]).hypot(estimate[1] - feet[1])),
        torso_height_m: height(&truth),
        strokes: waves.strokes(),
        sonar_distance_m: sonar_covered(world.robot(), sonar0, last.sonar),
        odometry_distance_m: odometry.forward_m(),
        work_j,
        cost_of_transport: (distance_m >= MIN_TRANSPORT_M).then(|| work_j / (m_g * distance_m)),
        servo_stiffness_scale: world.config().servo_stiffness_scale,
        push: push.map(|(_, r)| r),
        poses: gait
            .poses_commanded()
            .map(<[u8]>::to_vec)
            .unwrap_or_default(),
        velocity: velocity.map(|v| v.finish(&start, &truth)),
    })
}

/// The least forward distance a cost of transport is given for, metres: below it the
/// ratio measures standing, not walking.
pub const MIN_TRANSPORT_M: f64 = 0.05;

/// Mean sonar distance decrease, only when both readings of both sonars are inside
/// the range (a clipped or missing echo says nothing about distance).
fn sonar_covered(robot: &RobotModel, before: [f64; 2], after: [f64; 2]) -> Option<f64> {
    let s = &robot.sonar;
    let ok = |v: f64| v > s.min_range_m && v < s.max_range_m;
    before
        .iter()
        .chain(&after)
        .all(|&v| ok(v))
        .then(|| 0.5 * ((before[0] - after[0]) + (before[1] - after[1])))
}

use gait_tasks::wrap_rad as wrap;

/// The mean of some values, `None` for none.
fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    (n > 0).then(|| sum / n as f64)
}

/// How often each library pose was commanded over `rows` (their `poses`), the most
/// commanded first (ties by id); empty when no row names any.
pub fn pose_counts(rows: &[TrialResult]) -> Vec<(u8, usize)> {
    let mut counts = std::collections::BTreeMap::<u8, usize>::new();
    for id in rows.iter().flat_map(|r| &r.poses) {
        *counts.entry(*id).or_default() += 1;
    }
    let mut out: Vec<(u8, usize)> = counts.into_iter().collect();
    out.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    out
}

/// [`summarise`] for the trials of `config`'s activity: a turn's speed is its rate of
/// turning, not of walking, and a posture has none.
pub fn summarise_activity(rows: &[TrialResult], config: &TrialConfig) -> EvalSummary {
    let mut summary = summarise(rows, config.goal_distance_m);
    if config.activity.holds() {
        summary.goal_speed_cm_s = None;
    }
    if config.activity.measure() == Measure::Angle {
        summary.turn_rate_deg_s = summary
            .mean_time_to_goal_s
            .map(|t| config.goal_turn_deg / t);
        summary.goal_speed_cm_s = None;
    }
    summary
}

/// Means, median and counts over the rows.
pub fn summarise(rows: &[TrialResult], goal_distance_m: f64) -> EvalSummary {
    let n = rows.len().max(1) as f64;
    let mut times: Vec<f64> = rows.iter().filter_map(|r| r.time_to_goal_s).collect();
    times.sort_by(f64::total_cmp);
    let mean_time = (!times.is_empty()).then(|| times.iter().sum::<f64>() / times.len() as f64);
    let median = (!times.is_empty()).then(|| {
        let m = times.len() / 2;
        if times.len() % 2 == 1 {
            times[m]
        } else {
            0.5 * (times[m - 1] + times[m])
        }
    });
    EvalSummary {
        trials: rows.len(),
        reached_goal: times.len(),
        mean_time_to_goal_s: mean_time,
        median_time_to_goal_s: median,
        goal_speed_cm_s: mean_time.map(|t| 100.0 * goal_distance_m / t),
        mean_speed_cm_s: rows.iter().map(|r| r.mean_speed_cm_s).sum::<f64>() / n,
        mean_distance_m: rows.iter().map(|r| r.distance_m).sum::<f64>() / n,
        falls: rows.iter().filter(|r| r.fell).count(),
        deviations: rows.iter().filter(|r| r.left_deviation_limit).count(),
        max_yaw_deg: rows.iter().map(|r| r.max_yaw_deg).fold(0.0, f64::max),
        cost_of_transport: mean(rows.iter().filter_map(|r| r.cost_of_transport)),
        mean_turned_deg: rows.iter().map(|r| r.turned_deg).sum::<f64>() / n,
        max_drift_m: rows.iter().map(|r| r.max_drift_m).fold(0.0, f64::max),
        max_off_course_m: rows.iter().filter_map(|r| r.off_course_m).reduce(f64::max),
        mean_odometry_error_m: mean(rows.iter().filter_map(|r| r.odometry_error_m)),
        turn_rate_deg_s: None,
        mean_torso_height_m: rows.iter().map(|r| r.torso_height_m).sum::<f64>() / n,
        mean_strokes: rows.iter().map(|r| r.strokes as f64).sum::<f64>() / n,
    }
}
/// The sensor noise of the harder test: a standard deviation per sensor of 0.002 rad
/// (encoders), 0.3 N (FSRs), 0.005 rad (inertial unit), 5 mm (sonars).
pub const ROBUST_NOISE: SensorNoise = SensorNoise {
    joint_rad: 0.002,
    fsr_n: 0.3,
    imu_angle_rad: 0.005,
    sonar_m: 0.005,
};

/// A number with `digits` decimals, or "-".
pub(crate) fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".to_owned(), |x| format!("{x:.digits$}"))
}
