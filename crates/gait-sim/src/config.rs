//! Settings of a world.

use serde::{Deserialize, Serialize};

use crate::{SimError, Terrain};

/// Gaussian sensor noise, standard deviations. All zero by default (noise off).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorNoise {
    /// Joint encoders, radians.
    pub joint_rad: f64,
    /// Each FSR, newtons.
    pub fsr_n: f64,
    /// TorsoAngleX/Y and yaw, radians.
    pub imu_angle_rad: f64,
    /// Each sonar, metres.
    pub sonar_m: f64,
}

impl SensorNoise {
    /// The first field that is not a non-negative, finite standard deviation, with its
    /// value; None when all are.
    pub fn invalid_field(&self) -> Option<(&'static str, f64)> {
        [
            ("joint_rad", self.joint_rad),
            ("fsr_n", self.fsr_n),
            ("imu_angle_rad", self.imu_angle_rad),
            ("sonar_m", self.sonar_m),
        ]
        .into_iter()
        .find(|(_, v)| !(*v >= 0.0 && v.is_finite()))
    }
}

/// The shape of the friction cone of every contact (MuJoCo's `opt.cone`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionCone {
    /// MuJoCo's default: the cone approximated by a pyramid of four edges.
    Pyramidal,
    /// The exact (elliptic) cone: slower to solve, no pyramid's anisotropy.
    Elliptic,
}

/// `skip_serializing_if` of a scale whose default is 1: a config file written
/// before the field existed keeps its text.
fn is_one(v: &f64) -> bool {
    *v == 1.0
}

/// `skip_serializing_if` of an amount whose default is 0.
fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// Settings of a [`crate::World`].
///
/// The physics fields after `servo_stiffness_scale` (damping, masses, armature,
/// joint friction, contact softness, friction cone) are for domain randomisation and
/// robustness tests; each leaves the model as its file writes it at its default, and
/// is left out of the serialised text there, so that configs written before it
/// existed read and write the same.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// Physics step, seconds. Default 0.002.
    pub timestep_s: f64,
    /// Distance from the robot's starting torso origin to the face of the wall ahead, metres. Default 0.5.
    pub wall_distance_m: f64,
    /// Time the robot is left to settle in `StandInit` before the standing state is saved, seconds. Default 1.0.
    pub settle_s: f64,
    /// Sensor noise (off by default).
    pub noise: SensorNoise,
    /// Seed of the sensor-noise stream. Default 0.
    pub seed: u64,
    /// Factor on every servo's stiffness (the position gain kp of the MJCF), for
    /// robustness tests: 1.1 is 10 % stiffer. Default 1.0, the model as written.
    pub servo_stiffness_scale: f64,
    /// Factor on every servo's damping (the velocity gain kv of the MJCF), as
    /// `servo_stiffness_scale` is on its stiffness: 1.1 is 10 % more damped. Within
    /// [0.5, 2]. Default 1.0, the model as written.
    #[serde(skip_serializing_if = "is_one")]
    pub servo_damping_scale: f64,
    /// Factor on the mass and the rotational inertia of every body of the robot (a
    /// denser robot of the same shape and centres of mass): 1.1 is 10 % heavier.
    /// Within [0.5, 2]. Default 1.0, the model as written.
    #[serde(skip_serializing_if = "is_one")]
    pub link_mass_scale: f64,
    /// Factor on the torso body's own mass and inertia, on top of `link_mass_scale`
    /// (the arms, head and legs are bodies of their own). Within [0.5, 2]. Default 1.0.
    #[serde(skip_serializing_if = "is_one")]
    pub torso_mass_scale: f64,
    /// Added to the armature (the rotor's reflected inertia) of every joint of the
    /// robot's joint table, kg·m². Within [0, 0.1]. Default 0 (the NAO's file: 0.03
    /// on a leg joint, 0.005 on an arm's).
    #[serde(skip_serializing_if = "is_zero")]
    pub joint_armature_add: f64,
    /// Dry friction (MuJoCo's `frictionloss`) of every joint of the robot's joint
    /// table, N·m, in place of the file's. Within [0, 1]. Default none: the file's
    /// (the NAO's: 0.02, 0 on the hands).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_friction_loss: Option<f64>,
    /// Time constant of every contact (MuJoCo's `solref[0]` on every geom, the
    /// damping ratio kept), seconds: larger is softer. At least two physics steps
    /// (below, MuJoCo would quietly clamp it) and at most 0.1. Default none: the
    /// file's (MuJoCo's 0.02 in every shipped robot).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_timeconst_s: Option<f64>,
    /// The friction cone of every contact (MuJoCo's `opt.cone`). Default none: the
    /// file's (pyramidal in every shipped robot).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction_cone: Option<FrictionCone>,
    /// What the robot walks on. Default the robot file's flat floor.
    pub terrain: Terrain,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            timestep_s: 0.002,
            wall_distance_m: 0.5,
            settle_s: 1.0,
            noise: SensorNoise::default(),
            seed: 0,
            servo_stiffness_scale: 1.0,
            servo_damping_scale: 1.0,
            link_mass_scale: 1.0,
            torso_mass_scale: 1.0,
            joint_armature_add: 0.0,
            joint_friction_loss: None,
            contact_timeconst_s: None,
            friction_cone: None,
            terrain: Terrain::default(),
        }
    }
}

impl SimConfig {
    /// Checks every value once; the world refuses a config that fails this.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = SimError::config;
        if !(self.timestep_s > 0.0 && self.timestep_s <= 0.01) {
            return bad("timestep_s", self.timestep_s, "must be in (0, 0.01] s");
        }
        if !(self.wall_distance_m > 0.1 && self.wall_distance_m.is_finite()) {
            return bad(
                "wall_distance_m",
                self.wall_distance_m,
                "must be more than 0.1 m",
            );
        }
        if !(self.settle_s >= 0.0 && self.settle_s.is_finite()) {
            return bad(
                "settle_s",
                self.settle_s,
                "must be a non-negative number of seconds",
            );
        }
        let k = self.servo_stiffness_scale;
        if !(k.is_finite() && (0.5..=2.0).contains(&k)) {
            return bad("servo_stiffness_scale", k, "must be in [0.5, 2]");
        }
        self.validate_physics()?;
        if let Some((field, v)) = self.noise.invalid_field() {
            let field = match field {
                "joint_rad" => "noise.joint_rad",
                "fsr_n" => "noise.fsr_n",
                "imu_angle_rad" => "noise.imu_angle_rad",
                "sonar_m" => "noise.sonar_m",
                other => other,
            };
            return bad(field, v, "must be a non-negative standard deviation");
        }
        self.terrain.validate()
    }

    /// The checks of the fields after `servo_stiffness_scale`.
    fn validate_physics(&self) -> Result<(), SimError> {
        let bad = SimError::config;
        let within = |field, v: f64, low: f64, high: f64, reason| {
            if v.is_finite() && (low..=high).contains(&v) {
                Ok(())
            } else {
                bad(field, v, reason)
            }
        };
        let d = self.servo_damping_scale;
        within("servo_damping_scale", d, 0.5, 2.0, "must be in [0.5, 2]")?;
        let m = self.link_mass_scale;
        within("link_mass_scale", m, 0.5, 2.0, "must be in [0.5, 2]")?;
        let m = self.torso_mass_scale;
        within("torso_mass_scale", m, 0.5, 2.0, "must be in [0.5, 2]")?;
        let a = self.joint_armature_add;
        within(
            "joint_armature_add",
            a,
            0.0,
            0.1,
            "must be in [0, 0.1] kg·m²",
        )?;
        if let Some(f) = self.joint_friction_loss {
            within("joint_friction_loss", f, 0.0, 1.0, "must be in [0, 1] N·m")?;
        }
        if let Some(t) = self.contact_timeconst_s {
            let low = 2.0 * self.timestep_s;
            if !(t.is_finite() && t >= low && t <= 0.1) {
                return Err(SimError::Config {
                    field: "contact_timeconst_s",
                    value: t.to_string(),
                    reason: format!(
                        "must be in [{low}, 0.1] s: at least two physics steps of {} s",
                        self.timestep_s
                    ),
                });
            }
        }
        Ok(())
    }

    /// The whole number of physics steps nearest to `seconds`, at least one: for
    /// intervals (a check every 20 ms) that need not be exact multiples of the step.
    ///
    /// ```
    /// let c = gait_sim::SimConfig::default();
    /// assert_eq!(c.steps_near(0.02), 10);
    /// assert_eq!(c.steps_near(0.0), 1);
    /// ```
    pub fn steps_near(&self, seconds: f64) -> usize {
        ((seconds / self.timestep_s).round() as usize).max(1)
    }

    /// How many physics steps make `seconds`; an error unless it is a whole number
    /// (within 1e-9 s) of at least one step. `what` names the interval in the error.
    ///
    /// ```
    /// let c = gait_sim::SimConfig::default();
    /// assert_eq!(c.steps_per(0.15, "action_time_s").unwrap(), 75);
    /// assert!(c.steps_per(0.1011, "action_time_s").is_err());
    /// ```
    pub fn steps_per(&self, seconds: f64, what: &'static str) -> Result<usize, SimError> {
        let n = (seconds / self.timestep_s).round();
        if !n.is_finite() || n < 1.0 || (n * self.timestep_s - seconds).abs() > 1e-9 {
            return Err(SimError::Config {
                field: what,
                value: seconds.to_string(),
                reason: format!(
                    "must be a whole multiple of the physics step {} s",
                    self.timestep_s
                ),
            });
        }
        Ok(n as usize)
    }
}
