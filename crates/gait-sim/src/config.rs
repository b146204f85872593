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

/// Settings of a [`crate::World`].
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
