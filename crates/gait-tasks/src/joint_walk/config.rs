//! The settings of [`super::JointWalkEnv`]: time, posture, command, rewards,
//! randomisation. Every field has its unit and default; [`JointWalkConfig::validate`]
//! checks them once and names the first that breaks its rule.

use gait_sim::{FrictionCone, SimConfig, Terrain};
use serde::{Deserialize, Serialize};

use crate::TaskError;
use crate::error::invalid;

/// Settings of the continuous-control walk ([`super::JointWalkEnv`]).
///
/// The defaults follow B-Human's learned NAO walk (20 ms control, 1.5 Hz gait)
/// and MuJoCo Playground's OP3 joystick task (bent-knee pose plus a scaled action);
/// see `docs/levels.md`, "The walk by continuous control".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct JointWalkConfig {
    /// Control period, seconds: one action every `control_dt_s`, a whole number of
    /// physics steps (checked against `SimConfig::timestep_s`). Default 0.02 (50 Hz).
    pub control_dt_s: f64,
    /// Radians of target per unit of action: target = default posture +
    /// `action_scale_rad` x action, action in [-1, 1]. Default 0.25.
    pub action_scale_rad: f64,
    /// Added to StandInit's hip pitch on both legs for the default posture, radians.
    /// Default 0.0: the NAO's StandInit (hip -20, knee 50, ankle -30 degrees) is
    /// already more bent than B-Human's walk posture (-11.5, 23, -14 degrees). With
    /// zero actions both stand 5 s (measured: StandInit upright, torso 0.313 m high;
    /// B-Human's 0.328 m, 3.6 degrees forward; `tests/joint_walk.rs`).
    pub hip_pitch_offset_rad: f64,
    /// Added to StandInit's knee pitch on both legs, radians. Default 0.0.
    pub knee_offset_rad: f64,
    /// Added to StandInit's ankle pitch on both legs, radians. Default 0.0.
    pub ankle_pitch_offset_rad: f64,
    /// Time to move the servo targets from StandInit to the default posture when the
    /// start state is made, seconds. Default 0.5.
    pub start_ramp_s: f64,
    /// Time the default posture is held before the start state is saved, seconds.
    /// Default 1.0.
    pub start_hold_s: f64,
    /// Frequency of the phase clock (a full cycle: a left and a right step), hertz.
    /// Default 1.5.
    pub gait_frequency_hz: f64,
    /// Forward speed command, m/s, in the start heading's frame. Within [-1, 1].
    /// Default 0.2.
    pub target_speed_m_s: f64,
    /// Episode length before truncation ([`gait_env::TimeLimit`]), seconds. Default 20.
    pub episode_s: f64,
    /// The sonars' wall ahead of the start (`SimConfig::wall_distance_m`, which this
    /// replaces), metres: far, so that the walk meets none (the observation holds no
    /// sonar). Default 30. (With the world's 0.5 m, every policy learned to walk into
    /// the wall and stop there, 0.42 m along.)
    pub wall_distance_m: f64,
    /// A fall: the torso origin's height above the terrain below this fraction of its
    /// height at the episode's start (ground truth). Default 0.6.
    pub fall_height_fraction: f64,
    /// A fall: the torso's tilt from the vertical above this, degrees (ground truth).
    /// Default 45.
    pub fall_tilt_deg: f64,
    /// The reward terms' weights.
    pub rewards: JointWalkRewards,
    /// Domain randomisation, per episode (all off by default).
    pub randomise: JointWalkRandomisation,
    /// Gaussian noise added to the observation (all off by default).
    pub observation_noise: ObservationNoise,
    /// A teacher's joint targets over one gait cycle, which the `imitation`
    /// term pays the walk for following; its period sets the phase clock in
    /// place of `gait_frequency_hz`. Default none (no teacher).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference: Option<super::ReferenceCycle>,
    /// The command walker's teacher: a cycle per point of a grid of commands,
    /// which the `imitation` term reads in place of `reference` at the command in
    /// force (the posture it walks about, under a still command); its period sets
    /// the phase clock. Needs `commands`. Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub command_reference: Option<super::ReferenceGrid>,
    /// The actions are added to the teacher's targets at the phase and command in
    /// force instead of to the default posture ([`super::Feedforward`]): the policy
    /// learns a residual on the teacher's walk. Needs a reference. Default false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub feedforward: bool,
    /// Velocity commands drawn per episode and within it: the environment becomes
    /// the command walker (`NaoCommandWalk-v1`), observing the command's three parts
    /// and paid for following it in the robot's frame (`target_speed_m_s` unused).
    /// Default none: the walk straight on at `target_speed_m_s` (`NaoJointWalk-v2`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub commands: Option<super::CommandSampling>,
    /// With `commands`: this command held in every episode in place of drawn
    /// ones (what `eval walker:DIR --command VX,VY,WZ` asks). Default none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub held_command: Option<super::Command>,
}

/// Weights of the named reward terms ([`super::JointWalkEnv`]'s `step`), each term
/// paid per control step. Penalties are written as positive weights; their terms are
/// negative. A good walking step earns about 1.5.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct JointWalkRewards {
    /// `progress`: weight of `clamp(v_x / target, -1, 1)`, the speed along the
    /// start heading as a share of the command: paid from the first shuffle on.
    /// Default 1.0.
    pub progress: f32,
    /// `velocity`: weight of `exp(-(v_x - target)^2 / sigma^2)`. Default 0.5.
    pub velocity: f32,
    /// The tracking kernel's width sigma, m/s. Narrow, so that standing still
    /// (0.2 m/s off) earns exp(-4) = 0.02 only (MuJoCo Playground issue 361: a wide
    /// kernel pays standing). Default 0.1.
    pub velocity_sigma_m_s: f64,
    /// `lateral`: penalty per (m/s)^2 of sideways torso speed. Default 2.0.
    pub lateral: f32,
    /// `yaw_rate`: penalty per (rad/s)^2 of torso yaw rate. Default 0.2.
    pub yaw_rate: f32,
    /// `heading`: penalty per rad^2 of the torso's yaw from its start heading (the
    /// walk goes straight on). Default 1.0.
    pub heading: f32,
    /// `upright`: penalty per rad^2 of torso tilt from the vertical. Default 1.0.
    pub upright: f32,
    /// `height`: penalty per m^2 of torso height off its start height. Default 50.
    pub height: f32,
    /// `gait`: weight of the phase clock's swing/stance term, the stance foot's load
    /// minus the swing foot's (FSR sums over the body weight, clamped to [-1, 1]).
    /// Default 0.3.
    pub gait: f32,
    /// `clearance`: weight of the swing foot's rise over its start height, paid up to
    /// `clearance_target_m` (ground truth). Default 0.2.
    pub clearance: f32,
    /// The swing foot's rise that earns the full `clearance`, metres. Default 0.02.
    pub clearance_target_m: f64,
    /// `action_rate`: penalty per unit of `|a_t - a_{t-1}|^2` (actions in [-1, 1]).
    /// Default 0.01.
    pub action_rate: f32,
    /// `work`: penalty per joule of the actuators' positive work. Default 0.5 (10 W
    /// of positive work costs 0.1 a control step).
    pub work: f32,
    /// `imitation`: weight of `exp(-mean_j (q_j - q_ref_j)^2 / sigma^2)` over the
    /// reference's joints at the phase clock's phase (with a `reference`; the
    /// term is 0 without one). Default 1.0.
    pub imitation: f32,
    /// The imitation kernel's width sigma, radians. Default 0.15.
    pub imitation_sigma_rad: f64,
    /// `turn` (command walker only): weight of `exp(-(yaw rate - command)^2 /
    /// sigma^2)`. Default 0.5.
    #[serde(skip_serializing_if = "is_default_turn")]
    pub turn: f32,
    /// The turn kernel's width sigma, rad/s: narrow, so that standing under a
    /// 0.3 rad/s command earns exp(-2.25) = 0.1 of it. Default 0.2.
    #[serde(skip_serializing_if = "is_default_turn_sigma")]
    pub turn_sigma_rad_s: f64,
    /// `turn_progress` (command walker only): weight of `clamp(yaw rate /
    /// command, 0, 1)`, the share of the commanded yaw rate made good, as
    /// `progress` is of the speed: paid from the first bit of turning the right
    /// way, where the narrow `turn` kernel pays nearly nothing until the rate is
    /// within a few tenths of the command. Default 0.
    #[serde(skip_serializing_if = "is_zero_f32")]
    pub turn_progress: f32,
    /// `alive`: paid every step the robot is up. Default 0.1.
    pub alive: f32,
    /// `fall`: penalty on the step that ends in a fall. Default 10.0 (more than a
    /// lunge's progress before it falls).
    pub fall: f32,
    /// Floor each step's reward, before `fall`, at zero (a term `floor` makes up
    /// the difference), as legged_gym's `only_positive_rewards`
    /// (`legged_robot_config.py`): a step up never pays less than a fall, so that
    /// a walker not yet able to follow a command is not paid to end its episode.
    /// Default false.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub positive_only: bool,
    /// The command walker's `progress` and `turn_progress` peak at the command: a
    /// share `r` of it made good pays `min(r, 2 - r)` (floored at 0) instead of
    /// `min(r, 1)`, so that going past the command is paid less, and going twice
    /// as fast nothing. Without it a walker that walks fast under every forward
    /// command loses only the narrow `velocity` kernel's pay. Default false.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub progress_tent: bool,
}

/// Per-episode domain randomisation; every draw from a stream of its own, derived
/// from the reset seed. All off by default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct JointWalkRandomisation {
    /// Servo stiffness drawn uniformly within ± this percentage of the world's
    /// (`SimConfig::servo_stiffness_scale`; the world is rebuilt). Within [0, 50].
    /// Default 0.
    pub stiffness_spread_pct: f64,
    /// Ground friction drawn uniformly in `[low, high]` (`Terrain::friction`; the
    /// world is rebuilt). Within [0.01, 5]. Default none: the terrain's own.
    pub friction_range: Option<[f64; 2]>,
    /// Every joint's start target offset by up to this, degrees, held for
    /// [`crate::START_SETTLE_S`] ([`gait_sim::World::hold_perturbed`]). Within
    /// [0, 10]. Default 0.
    pub start_perturbation_deg: f64,
    /// Action latency drawn uniformly in `0..=max_action_latency_steps`: a target
    /// reaches the servos that many control steps late. At most 5. Default 0.
    pub max_action_latency_steps: u32,
    /// The robot's every link mass and inertia drawn uniformly within ± this
    /// percentage of the world's (`SimConfig::link_mass_scale`; the world is
    /// rebuilt). Within [0, 30]. Default 0.
    #[serde(skip_serializing_if = "is_zero")]
    pub link_mass_spread_pct: f64,
    /// The torso's own mass and inertia drawn within ± this percentage of the
    /// world's, on top of the links' draw (`SimConfig::torso_mass_scale`; the world
    /// is rebuilt). Within [0, 30]. Default 0.
    #[serde(skip_serializing_if = "is_zero")]
    pub torso_mass_spread_pct: f64,
    /// Servo damping drawn uniformly within ± this percentage of the world's
    /// (`SimConfig::servo_damping_scale`; the world is rebuilt). Within [0, 50].
    /// Default 0.
    #[serde(skip_serializing_if = "is_zero")]
    pub damping_spread_pct: f64,
    /// Armature added to every joint's, drawn uniformly in `[low, high]`, kg·m², on
    /// top of the world's `SimConfig::joint_armature_add` (the world is rebuilt).
    /// Within [0, 0.1]. Default none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub armature_add_range: Option<[f64; 2]>,
    /// Every joint's dry friction drawn uniformly in `[low, high]`, N·m
    /// (`SimConfig::joint_friction_loss`; the world is rebuilt). Within [0, 1].
    /// Default none: the world's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction_loss_range: Option<[f64; 2]>,
    /// The physics step drawn uniformly from these, seconds
    /// (`SimConfig::timestep_s`; the world is rebuilt): `control_dt_s` must be a
    /// whole multiple of each, so that a control step stays the same time. Each in
    /// [1e-4, 0.01]. Default empty: the world's step.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub timestep_choices_s: Vec<f64>,
    /// The terrains an episode walks on, one drawn uniformly per episode, its bumps
    /// drawn from the episode's seed (the world is rebuilt); `friction_range`, if
    /// set, overrides a terrain's friction. Default empty: the world's terrain.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub terrains: Vec<Terrain>,
    /// The contact time constant (contact softness) drawn uniformly in `[low,
    /// high]`, seconds (`SimConfig::contact_timeconst_s`; the world is rebuilt).
    /// Within [0.002, 0.1], and each at least two of every physics step drawn.
    /// Default none: the world's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_timeconst_range_s: Option<[f64; 2]>,
    /// The friction cone drawn uniformly from these (`SimConfig::friction_cone`;
    /// the world is rebuilt). Default empty: the world's.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub friction_cones: Vec<FrictionCone>,
    /// Pushes on the torso's centre of mass: each an impulse drawn uniformly in
    /// `[low, high]` newton-seconds, horizontal, its direction drawn uniformly,
    /// spread over [`PUSH_DURATION_S`]. Within [0, 10]. Default none: no pushes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub push_impulse_range_n_s: Option<[f64; 2]>,
    /// Seconds from an episode's start to its first push and between pushes, drawn
    /// uniformly in `[low, high]`. Within [0.1, 600]. Default [2, 5].
    #[serde(skip_serializing_if = "is_default_push_interval")]
    pub push_interval_s: [f64; 2],
    /// Inertial unit latency drawn uniformly in `0..=max_imu_latency_steps`: the
    /// gravity direction and gyro observed are that many control steps old. At most
    /// 5. Default 0.
    #[serde(skip_serializing_if = "is_zero_u32")]
    pub max_imu_latency_steps: u32,
}

const DEFAULT_TURN: f32 = 0.5;
const DEFAULT_TURN_SIGMA_RAD_S: f64 = 0.2;

fn is_default_turn(v: &f32) -> bool {
    *v == DEFAULT_TURN
}

fn is_zero_f32(v: &f32) -> bool {
    *v == 0.0
}

fn is_default_turn_sigma(v: &f64) -> bool {
    *v == DEFAULT_TURN_SIGMA_RAD_S
}

/// How long a training push lasts, seconds (as `eval`'s pushes).
pub const PUSH_DURATION_S: f64 = 0.1;

/// The seconds between pushes unless set.
const DEFAULT_PUSH_INTERVAL_S: [f64; 2] = [2.0, 5.0];

fn is_default_push_interval(v: &[f64; 2]) -> bool {
    *v == DEFAULT_PUSH_INTERVAL_S
}

fn is_zero_u32(v: &u32) -> bool {
    *v == 0
}

/// `skip_serializing_if` of a spread whose default is 0: configs written before
/// the field existed keep their text.
fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// Standard deviations of Gaussian noise on the observation, drawn from the
/// environment's own stream (the world's `SimConfig::noise` adds to it if set).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObservationNoise {
    /// On each leg joint's encoder, radians. Default 0.
    pub encoder_rad: f64,
    /// On the inertial unit's roll and pitch (TorsoAngleX/Y), radians. Default 0.
    pub imu_angle_rad: f64,
    /// On each gyro axis, rad/s. Default 0.
    pub gyro_rad_s: f64,
}

impl Default for JointWalkConfig {
    fn default() -> Self {
        JointWalkConfig {
            control_dt_s: 0.02,
            action_scale_rad: 0.25,
            hip_pitch_offset_rad: 0.0,
            knee_offset_rad: 0.0,
            ankle_pitch_offset_rad: 0.0,
            start_ramp_s: 0.5,
            start_hold_s: 1.0,
            gait_frequency_hz: 1.5,
            target_speed_m_s: 0.2,
            episode_s: 20.0,
            wall_distance_m: 30.0,
            fall_height_fraction: 0.6,
            fall_tilt_deg: 45.0,
            rewards: JointWalkRewards::default(),
            randomise: JointWalkRandomisation::default(),
            observation_noise: ObservationNoise::default(),
            reference: None,
            command_reference: None,
            feedforward: false,
            commands: None,
            held_command: None,
        }
    }
}

impl Default for JointWalkRewards {
    fn default() -> Self {
        JointWalkRewards {
            progress: 1.0,
            velocity: 0.5,
            velocity_sigma_m_s: 0.1,
            lateral: 2.0,
            yaw_rate: 0.2,
            heading: 1.0,
            upright: 1.0,
            height: 50.0,
            gait: 0.3,
            clearance: 0.2,
            clearance_target_m: 0.02,
            action_rate: 0.01,
            work: 0.5,
            imitation: 1.0,
            imitation_sigma_rad: 0.15,
            turn: DEFAULT_TURN,
            turn_sigma_rad_s: DEFAULT_TURN_SIGMA_RAD_S,
            turn_progress: 0.0,
            alive: 0.1,
            fall: 10.0,
            positive_only: false,
            progress_tent: false,
        }
    }
}

impl Default for JointWalkRandomisation {
    fn default() -> Self {
        JointWalkRandomisation {
            stiffness_spread_pct: 0.0,
            friction_range: None,
            start_perturbation_deg: 0.0,
            max_action_latency_steps: 0,
            link_mass_spread_pct: 0.0,
            torso_mass_spread_pct: 0.0,
            damping_spread_pct: 0.0,
            armature_add_range: None,
            friction_loss_range: None,
            timestep_choices_s: Vec::new(),
            terrains: Vec::new(),
            contact_timeconst_range_s: None,
            friction_cones: Vec::new(),
            push_impulse_range_n_s: None,
            push_interval_s: DEFAULT_PUSH_INTERVAL_S,
            max_imu_latency_steps: 0,
        }
    }
}

/// `Err` naming `field` unless `value` lies in `[low, high]` (and is finite).
pub(super) fn within(
    field: &str,
    value: f64,
    low: f64,
    high: f64,
    unit: &str,
) -> Result<(), TaskError> {
    if value.is_finite() && (low..=high).contains(&value) {
        Ok(())
    } else {
        Err(invalid(
            format!("joint_walk.{field}"),
            value,
            format!("must be in [{low}, {high}] {unit}"),
        ))
    }
}

impl JointWalkConfig {
    /// Checks every setting once, and the control period against `sim`'s physics
    /// step; the error names the field and its value.
    pub fn validate(&self, sim: &SimConfig) -> Result<(), TaskError> {
        self.physics_steps_per_control(sim).map(|_| ())
    }

    /// The physics steps of one control step, after [`JointWalkConfig::validate`]'s
    /// checks: `control_dt_s` must be a whole multiple of `sim.timestep_s`.
    pub fn physics_steps_per_control(&self, sim: &SimConfig) -> Result<usize, TaskError> {
        sim.validate()?;
        let steps = sim.steps_per(self.control_dt_s, "joint_walk.control_dt_s")?;
        within("control_dt_s", self.control_dt_s, 1e-3, 0.1, "s")?;
        within("action_scale_rad", self.action_scale_rad, 0.0, 1.0, "rad")?;
        within(
            "hip_pitch_offset_rad",
            self.hip_pitch_offset_rad,
            -0.5,
            0.5,
            "rad",
        )?;
        within("knee_offset_rad", self.knee_offset_rad, -0.5, 0.5, "rad")?;
        within(
            "ankle_pitch_offset_rad",
            self.ankle_pitch_offset_rad,
            -0.5,
            0.5,
            "rad",
        )?;
        within("start_ramp_s", self.start_ramp_s, 0.0, 5.0, "s")?;
        within("start_hold_s", self.start_hold_s, 0.0, 10.0, "s")?;
        within("gait_frequency_hz", self.gait_frequency_hz, 0.1, 5.0, "Hz")?;
        within("target_speed_m_s", self.target_speed_m_s, -1.0, 1.0, "m/s")?;
        within("episode_s", self.episode_s, self.control_dt_s, 3600.0, "s")?;
        within("wall_distance_m", self.wall_distance_m, 0.2, 1000.0, "m")?;
        within(
            "fall_height_fraction",
            self.fall_height_fraction,
            0.1,
            0.95,
            "",
        )?;
        within("fall_tilt_deg", self.fall_tilt_deg, 5.0, 90.0, "degrees")?;
        self.rewards.validate()?;
        self.randomise.validate(self.control_dt_s, sim)?;
        if let Some(c) = &self.commands {
            c.validate()?;
        }
        if let Some(grid) = &self.command_reference {
            if self.commands.is_none() {
                return Err(invalid(
                    "joint_walk.command_reference",
                    format!("{} cycles", grid.cycles.len()),
                    "teaches the command walker: set [joint_walk.task.commands] too",
                ));
            }
            let first = grid.cycles.first().map(|c| c.period_s);
            if let (Some(r), Some(period_s)) = (&self.reference, first)
                && (period_s - r.period_s).abs() > 1e-9
            {
                return Err(invalid(
                    "joint_walk.command_reference.cycles[0].period_s",
                    period_s,
                    format!("must be the reference's period, {} s", r.period_s),
                ));
            }
        }
        if let Some(c) = self.held_command {
            if self.commands.is_none() {
                return Err(invalid(
                    "joint_walk.held_command",
                    format!("{:?}", c.parts()),
                    "holds a command of the command walker: set [joint_walk.task.commands] too",
                ));
            }
            c.validate()?;
        }
        let n = &self.observation_noise;
        within(
            "observation_noise.encoder_rad",
            n.encoder_rad,
            0.0,
            0.5,
            "rad",
        )?;
        within(
            "observation_noise.imu_angle_rad",
            n.imu_angle_rad,
            0.0,
            0.5,
            "rad",
        )?;
        within(
            "observation_noise.gyro_rad_s",
            n.gyro_rad_s,
            0.0,
            5.0,
            "rad/s",
        )?;
        Ok(steps)
    }

    /// The phase clock's frequency, hertz: the reference's cycle when there is
    /// one (the command grid's, else the single cycle's), else `gait_frequency_hz`.
    pub fn clock_hz(&self) -> f64 {
        let grid = (self.command_reference.as_ref()).and_then(|g| g.cycles.first());
        (grid.or(self.reference.as_ref())).map_or(self.gait_frequency_hz, |r| 1.0 / r.period_s)
    }

    /// The teacher's joints on `robot`, in its frames' order: the command grid's
    /// when there is one, else the single cycle's; none without a teacher.
    pub fn teacher_joints(
        &self,
        robot: &gait_robot::RobotModel,
    ) -> Result<Option<Vec<gait_robot::JointId>>, TaskError> {
        match (&self.command_reference, &self.reference) {
            (Some(g), _) => g.resolve(robot).map(Some),
            (None, Some(r)) => r.resolve(robot).map(Some),
            (None, None) => Ok(None),
        }
    }

    /// The teacher's targets at `phase` under `command` (none: the walk straight
    /// on), in [`teacher_joints`](Self::teacher_joints)' order: the command grid's
    /// cycle of the command, its posture under a still command, else the single
    /// cycle's; none without a teacher. What `imitation` pays and `feedforward`
    /// adds the actions to.
    pub fn teacher_targets(
        &self,
        command: Option<&super::Command>,
        phase: f64,
    ) -> Option<Vec<f64>> {
        match (&self.command_reference, command) {
            (Some(grid), Some(c)) if c.is_still() => Some(grid.posture(c.parts())),
            (Some(grid), Some(c)) => Some(grid.at(c.parts(), phase)),
            _ => self.reference.as_ref().map(|r| r.at(phase)),
        }
    }

    /// The phase clock after `steps` control steps, in [0, 1).
    pub fn phase_after(&self, steps: u32) -> f64 {
        (f64::from(steps) * self.control_dt_s * self.clock_hz()).fract()
    }

    /// Components of command in the observation: 3 for the command walker (forward
    /// and sideways speeds, yaw rate), else 1 (the forward speed).
    pub fn command_dims(&self) -> usize {
        if self.commands.is_some() { 3 } else { 1 }
    }

    /// Control steps of an episode before the time limit: `episode_s` over
    /// `control_dt_s`, rounded, at least one.
    pub fn max_episode_steps(&self) -> u32 {
        ((self.episode_s / self.control_dt_s).round() as u32).max(1)
    }
}

impl JointWalkRewards {
    fn validate(&self) -> Result<(), TaskError> {
        let weights = [
            ("progress", self.progress),
            ("velocity", self.velocity),
            ("lateral", self.lateral),
            ("yaw_rate", self.yaw_rate),
            ("heading", self.heading),
            ("upright", self.upright),
            ("height", self.height),
            ("gait", self.gait),
            ("clearance", self.clearance),
            ("action_rate", self.action_rate),
            ("work", self.work),
            ("imitation", self.imitation),
            ("turn", self.turn),
            ("turn_progress", self.turn_progress),
            ("alive", self.alive),
            ("fall", self.fall),
        ];
        for (name, w) in weights {
            within(&format!("rewards.{name}"), f64::from(w), 0.0, 1e3, "")?;
        }
        let s = self.imitation_sigma_rad;
        within("rewards.imitation_sigma_rad", s, 1e-3, 2.0, "rad")?;
        let sigma = self.velocity_sigma_m_s;
        within("rewards.velocity_sigma_m_s", sigma, 1e-3, 10.0, "m/s")?;
        let sigma = self.turn_sigma_rad_s;
        within("rewards.turn_sigma_rad_s", sigma, 1e-3, 10.0, "rad/s")?;
        within(
            "rewards.clearance_target_m",
            self.clearance_target_m,
            1e-3,
            0.2,
            "m",
        )
    }
}

/// `Err` naming `field` unless `range` is `[low, high]` with `min <= low <= high <=
/// max`.
fn range_within(
    field: &str,
    range: Option<[f64; 2]>,
    min: f64,
    max: f64,
    unit: &str,
) -> Result<(), TaskError> {
    match range {
        Some([low, high]) => {
            within(field, low, min, max, unit)?;
            within(field, high, low, max, unit)
        }
        None => Ok(()),
    }
}

impl JointWalkRandomisation {
    /// Checks every range once, and each physics step drawn against `control_dt_s`
    /// and `sim`'s other settings; the error names the field and its value.
    pub fn validate(&self, control_dt_s: f64, sim: &SimConfig) -> Result<(), TaskError> {
        self.validate_spreads()?;
        self.validate_physics(control_dt_s, sim)
    }

    fn validate_spreads(&self) -> Result<(), TaskError> {
        within(
            "randomise.stiffness_spread_pct",
            self.stiffness_spread_pct,
            0.0,
            50.0,
            "%",
        )?;
        range_within(
            "randomise.friction_range",
            self.friction_range,
            0.01,
            5.0,
            "",
        )?;
        let deg = self.start_perturbation_deg;
        within(
            "randomise.start_perturbation_deg",
            deg,
            0.0,
            10.0,
            "degrees",
        )?;
        for (name, steps) in [
            ("max_action_latency_steps", self.max_action_latency_steps),
            ("max_imu_latency_steps", self.max_imu_latency_steps),
        ] {
            let field = format!("randomise.{name}");
            within(&field, f64::from(steps), 0.0, 5.0, "control steps")?;
        }
        let impulse = self.push_impulse_range_n_s;
        range_within(
            "randomise.push_impulse_range_n_s",
            impulse,
            0.0,
            10.0,
            "N·s",
        )?;
        let interval = Some(self.push_interval_s);
        range_within("randomise.push_interval_s", interval, 0.1, 600.0, "s")?;
        let spreads = [
            ("link_mass_spread_pct", self.link_mass_spread_pct, 30.0),
            ("torso_mass_spread_pct", self.torso_mass_spread_pct, 30.0),
            ("damping_spread_pct", self.damping_spread_pct, 50.0),
        ];
        for (name, pct, max) in spreads {
            within(&format!("randomise.{name}"), pct, 0.0, max, "%")?;
        }
        Ok(())
    }

    /// The ranges of joint armature and friction, and the physics steps: each a
    /// step `control_dt_s` is a whole multiple of, and one `sim` accepts.
    fn validate_physics(&self, control_dt_s: f64, sim: &SimConfig) -> Result<(), TaskError> {
        let armature = self.armature_add_range;
        range_within("randomise.armature_add_range", armature, 0.0, 0.1, "kg·m²")?;
        let friction = self.friction_loss_range;
        range_within("randomise.friction_loss_range", friction, 0.0, 1.0, "N·m")?;
        for &dt in &self.timestep_choices_s {
            within("randomise.timestep_choices_s", dt, 1e-4, 0.01, "s")?;
            let drawn = SimConfig {
                timestep_s: dt,
                ..sim.clone()
            };
            if drawn.steps_per(control_dt_s, "control_dt_s").is_err() {
                return Err(invalid(
                    "joint_walk.randomise.timestep_choices_s",
                    dt,
                    format!("control_dt_s = {control_dt_s} s must be a whole multiple of it"),
                ));
            }
            // A step the rest of the world's settings refuse (a contact time
            // constant under two steps of it) is refused here, not at a reset.
            drawn.validate()?;
        }
        let softness = self.contact_timeconst_range_s;
        range_within(
            "randomise.contact_timeconst_range_s",
            softness,
            0.002,
            0.1,
            "s",
        )?;
        if let Some([low, _]) = softness {
            let longest = (self.timestep_choices_s.iter().copied()).fold(sim.timestep_s, f64::max);
            if low < 2.0 * longest {
                return Err(invalid(
                    "joint_walk.randomise.contact_timeconst_range_s",
                    low,
                    format!("must be at least two physics steps ({longest} s each)"),
                ));
            }
        }
        for (k, terrain) in self.terrains.iter().enumerate() {
            terrain.validate().map_err(|e| {
                invalid(
                    format!("joint_walk.randomise.terrains[{k}]"),
                    &terrain.name,
                    e.to_string(),
                )
            })?;
        }
        Ok(())
    }

    /// Whether an episode may need a world built with other physics settings.
    pub(crate) fn rebuilds_world(&self) -> bool {
        self.stiffness_spread_pct > 0.0
            || self.friction_range.is_some()
            || self.link_mass_spread_pct > 0.0
            || self.torso_mass_spread_pct > 0.0
            || self.damping_spread_pct > 0.0
            || self.armature_add_range.is_some()
            || self.friction_loss_range.is_some()
            || !self.timestep_choices_s.is_empty()
            || !self.terrains.is_empty()
            || self.contact_timeconst_range_s.is_some()
            || !self.friction_cones.is_empty()
    }
}
