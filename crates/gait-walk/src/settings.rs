//! Walk settings, after NAOqi's move config (data sheet §7), validated once.
//!
//! Two presets: [`WalkSettings::normal`] (NAOqi's default `MaxStepX` = 0.04 m) and
//! [`WalkSettings::fast`] (0.06 m, the "speed walk" of Aldebaran's example). Every
//! other value is the same in both. Where the data sheet has no number the choice is
//! ours and the field says so.

use serde::{Deserialize, Serialize};

use crate::error::SettingsError;
use crate::path::Velocity;
use crate::swing::SwingProfile;

/// Physics step the control tick must be a multiple of, seconds (gait-sim's step).
pub const PHYSICS_STEP_S: f64 = 0.002;

/// Settings of the walking engine. Read from TOML with unknown fields refused;
/// missing fields take the `normal` value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WalkSettings {
    /// Control tick, seconds; a multiple of 0.002 s (the physics step). Default 0.01.
    pub dt_s: f64,
    /// Forward distance from the support foot to where the swing foot lands, metres.
    /// NAOqi `MaxStepX`: 0.04 default (`normal`), 0.06 recommended maximum (`fast`).
    pub step_length_m: f64,
    /// Peak height of the swing foot's sole, metres. NAOqi `StepHeight` default 0.02.
    pub step_height_m: f64,
    /// Lateral distance between the two ankles while walking, metres. Default 0.10:
    /// our StandInit (hips at ±0.05 m); NAOqi 1.x uses 0.095 and `MaxStepY` never
    /// lets the feet come closer than 0.101 (data sheet §7.1-7.2).
    pub foot_separation_m: f64,
    /// Height of the Torso frame origin above the floor while walking, metres.
    /// Default 0.300: NAOqi 1.x gives 0.315 as its average torso height (data sheet
    /// §7.2); we walk 1.5 cm lower because with 0.4 s steps the `fast` swing asks the
    /// pitch joints for 6.77 rad/s at 0.305 m, above their 6.40 rad/s rating (data
    /// sheet §2.1); at 0.300 m they peak at 6.35 rad/s. StandInit is 0.313 m.
    pub torso_height_m: f64,
    /// Duration of one step (double plus single support), seconds. Default 0.4:
    /// **our choice**, tuned in the simulator; the data sheet found no absolute step
    /// period or frequency for NAOqi's `MaxStepFrequency` = 1, the value both NAOqi
    /// examples use. 0.5 s walked too, slower; 0.35 s made `fast` turn and fall.
    pub step_period_s: f64,
    /// Fraction of each step spent in double support (no unit). Default 1/3
    /// (data sheet §7.2).
    pub double_support_ratio: f64,
    /// Double support before the first step, seconds. Default 0.1: tuned in the
    /// simulator for the time to 8 cm (NAOqi 1.14 uses 0.6, NAOqi 1.x 0.4; data sheet
    /// §7.2). The preview also runs through the transition, so the CoM has
    /// `transition_s + start_double_support_s` = 0.2 s to start its swing: the model
    /// ZMP then swings well past the reference but stays on the soles.
    pub start_double_support_s: f64,
    /// Double support after the last step, seconds. Default 0.6 (as the start).
    pub end_double_support_s: f64,
    /// How far ahead the preview controller reads the ZMP reference, seconds.
    /// Default 0.8 (NAOqi's preview, data sheet §7.2).
    pub preview_horizon_s: f64,
    /// Weight of the ZMP error in the preview cost, 1/m². Default 1 (Kajita 2003).
    pub preview_q_e: f64,
    /// Weight of the jerk increment in the preview cost, s⁶/m². Default 1e-6
    /// (Kajita 2003).
    pub preview_r: f64,
    /// Whole-body CoM ahead of the Torso origin, metres, taken as constant. Default
    /// 0.007, measured in our simulator at StandInit.
    pub com_offset_x_m: f64,
    /// Whole-body CoM above the Torso origin (negative: below), metres, taken as
    /// constant. Default -0.054: CoM 0.258 m and torso 0.312 m above the floor at
    /// StandInit in our simulator.
    pub com_offset_z_m: f64,
    /// Planned ZMP under a foot, ahead of its ankle, metres. Default 0.020: the centre
    /// of the FSR rectangle (data sheet §4.1: rows at +70.25 and -30.25 mm).
    pub zmp_offset_x_m: f64,
    /// Time to go from StandInit to the walking posture before the first step,
    /// seconds. Default 0.1: our choice (the posture changes by 1.3 cm of torso
    /// height only).
    pub transition_s: f64,
    /// The optional feedback from the foot sensors and the inertial unit.
    pub stabilizer: StabilizerSettings,
    /// How the swing foot moves between lift-off and touch-down. Default
    /// `minimum_jerk` (the `normal` and `fast` walks).
    pub swing_profile: SwingProfile,
    /// Heading and gyro feedback (B-Human's kind; off by default, see
    /// [`FeedbackSettings`]).
    pub feedback: FeedbackSettings,
    /// The walk's velocity, when it walks by velocity (omnidirectional: forward,
    /// sideways, turning) instead of straight ahead by step length. Default none:
    /// straight ahead, `step_length_m` a step. With it, `step_length_m` is unused and
    /// each foot lands where the commanded path is at the end of its step.
    pub velocity: Option<Velocity>,
    /// Phase lead of the servo targets, seconds: each leg target is sent as its
    /// value extrapolated this far ahead along its last tick's change, to make up for
    /// the servos' lag (about 0.08 s to 63 % of a step in our simulator, the paper's
    /// motor response). Default 0 (none).
    pub servo_lead_s: f64,
    /// Largest share of a walk by velocity's path one step may take forward or
    /// sideways, metres (its velocity is refused beyond `max_step_m /
    /// step_period_s`). Default 0.08: NAOqi's largest `MaxStepX` (data sheet §7.1).
    /// At most 0.12; whether the legs reach is reported each tick (`reachable`).
    pub max_step_m: f64,
    /// How far below `torso_height_m` (the robot's walking height, from its file)
    /// this walk carries its torso, metres. Default 0. A mode's posture on any
    /// robot's body: `side` crouches 1.5 cm (docs/baseline.md).
    pub crouch_m: f64,
    /// Steps timed by the FSRs, and the ground's height from the legs (off by
    /// default; see [`TouchdownSettings`]).
    pub touchdown: TouchdownSettings,
}

/// Steps timed by the foot sensors ([`crate::touchdown`]; off by default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TouchdownSettings {
    /// Whether the swing foot's FSRs end (or hold) its step. Default false.
    pub enabled: bool,
    /// Share of the swing before which a load on the swing foot is not a touch-down
    /// (no unit, 0 to 1). Default 0.5: B-Human's and rUNSWift's half step.
    pub earliest_share: f64,
    /// Share of both feet's load on the swing foot that counts as its touch-down (no
    /// unit). Default 0.15: our choice, about 8 N of the NAO's 53 N, well above the
    /// FSRs' 1 N contact threshold and their noise.
    pub load_share: f64,
    /// Longest the plan holds for a late foot, seconds. Default 0.1: our choice,
    /// about the servos' lag (0.08 s to 63 %).
    pub max_wait_s: f64,
    /// How fast a late foot's target sinks below its ground while the plan holds,
    /// m/s. Default 0.05: our choice (5 mm in 0.1 s).
    pub sink_m_s: f64,
    /// Whether a touch-down measures the ground's height under the landed foot from
    /// the encoders' leg kinematics (the feet then stand and aim at it). Default
    /// false.
    pub ground_from_legs: bool,
    /// Largest height of one foot's ground above or below the other's, metres.
    /// Default 0.03.
    pub max_ground_m: f64,
}

impl Default for TouchdownSettings {
    fn default() -> Self {
        TouchdownSettings {
            enabled: false,
            earliest_share: 0.5,
            load_share: 0.15,
            max_wait_s: 0.1,
            sink_m_s: 0.05,
            ground_from_legs: false,
            max_ground_m: 0.03,
        }
    }
}

/// Closed-loop feedback of a walk by velocity (all gains 0 by default: open loop).
///
/// - **Heading**: at the start of each step the inertial unit's yaw is compared with
///   the yaw the path commands for now; `heading_gain` of the difference (at most
///   `max_heading_step_rad`) turns the path that the next footsteps follow, so the
///   walk follows the commanded path, not dead reckoning.
/// - **Gyro balance** (B-Human's walk: `WalkingEngine`'s gyro balance factors; HULKs
///   the same values): the gyro filtered as `gyro_filter · old + (1 − gyro_filter) ·
///   new` is added, times a gain, to the ankle and hip of the feet on the floor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FeedbackSettings {
    /// Fraction of the heading error taken out at each step (no unit, 0 to 1).
    /// Default 0 (off).
    pub heading_gain: f64,
    /// Largest heading correction of one step, radians. Default 0.1.
    pub max_heading_step_rad: f64,
    /// Weight of the old value in the gyro's low-pass filter (no unit). Default 0.6
    /// (B-Human: 0.6 old + 0.4 new, shared/SPEC.md).
    pub gyro_filter: f64,
    /// Support AnklePitch per rad/s of filtered pitch rate, rad/(rad/s). Default 0;
    /// B-Human and HULKs use 0.05 (shared/SPEC.md).
    pub gyro_ankle_pitch: f64,
    /// Support HipPitch per rad/s of filtered pitch rate, rad/(rad/s). Default 0;
    /// B-Human and HULKs use 0.01 (shared/SPEC.md).
    pub gyro_hip_pitch: f64,
    /// Support AnkleRoll per rad/s of filtered roll rate, rad/(rad/s). Default 0.
    pub gyro_ankle_roll: f64,
    /// Support HipRoll per rad/s of filtered roll rate, rad/(rad/s). Default 0.
    pub gyro_hip_roll: f64,
}

impl Default for FeedbackSettings {
    fn default() -> Self {
        FeedbackSettings {
            heading_gain: 0.0,
            max_heading_step_rad: 0.1,
            gyro_filter: 0.6,
            gyro_ankle_pitch: 0.0,
            gyro_hip_pitch: 0.0,
            gyro_ankle_roll: 0.0,
            gyro_hip_roll: 0.0,
        }
    }
}

impl FeedbackSettings {
    /// Whether any gain is on (the engine then needs measured values).
    pub fn enabled(&self) -> bool {
        [
            self.heading_gain,
            self.gyro_ankle_pitch,
            self.gyro_hip_pitch,
            self.gyro_ankle_roll,
            self.gyro_hip_roll,
        ]
        .iter()
        .any(|g| *g != 0.0)
    }
}

/// The light stabiliser (off by default; see [`crate::stabilizer`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StabilizerSettings {
    /// Whether measured values change the joint targets. Default false.
    pub enabled: bool,
    /// Ankle correction per unit of torso tilt, rad/rad. Default 0.3: our choice.
    pub torso_angle_gain: f64,
    /// Torso shift per metre of ZMP error (measured minus planned), m/m. Default 0.1:
    /// our choice.
    pub zmp_gain: f64,
    /// Largest ankle correction, radians. Default 0.1.
    pub max_ankle_correction: f64,
    /// Largest torso shift, metres. Default 0.01.
    pub max_torso_shift_m: f64,
}

impl Default for StabilizerSettings {
    fn default() -> Self {
        StabilizerSettings {
            enabled: false,
            torso_angle_gain: 0.3,
            zmp_gain: 0.1,
            max_ankle_correction: 0.1,
            max_torso_shift_m: 0.01,
        }
    }
}

impl Default for WalkSettings {
    fn default() -> Self {
        WalkSettings::normal()
    }
}

impl WalkSettings {
    /// NAOqi's default walk: `MaxStepX` 0.04 m.
    pub fn normal() -> WalkSettings {
        WalkSettings {
            dt_s: 0.01,
            step_length_m: 0.04,
            step_height_m: 0.02,
            foot_separation_m: 0.10,
            torso_height_m: 0.300,
            step_period_s: 0.4,
            double_support_ratio: 1.0 / 3.0,
            start_double_support_s: 0.1,
            end_double_support_s: 0.6,
            preview_horizon_s: 0.8,
            preview_q_e: 1.0,
            preview_r: 1e-6,
            com_offset_x_m: 0.007,
            com_offset_z_m: -0.054,
            zmp_offset_x_m: 0.020,
            transition_s: 0.1,
            stabilizer: StabilizerSettings::default(),
            swing_profile: SwingProfile::MinimumJerk,
            feedback: FeedbackSettings::default(),
            velocity: None,
            servo_lead_s: 0.0,
            max_step_m: 0.08,
            crouch_m: 0.0,
            touchdown: TouchdownSettings::default(),
        }
    }

    /// Aldebaran's "speed walk": `MaxStepX` 0.06 m, the rest as [`normal`](Self::normal).
    pub fn fast() -> WalkSettings {
        WalkSettings {
            step_length_m: 0.06,
            ..WalkSettings::normal()
        }
    }

    /// These settings with the robot file's walking body (`[walk]`): its foot
    /// separation, walking height, CoM offsets and planned ZMP. The NAO's file holds
    /// the values [`normal`](Self::normal) documents, so that for the NAO this changes
    /// nothing.
    ///
    /// ```
    /// use gait_robot::WalkBody;
    /// use gait_walk::WalkSettings;
    /// let body = WalkBody { foot_separation_m: 0.07, torso_height_m: 0.25,
    ///     com_offset_x_m: -0.01, com_offset_z_m: 0.03, zmp_offset_x_m: 0.0 };
    /// let s = WalkSettings::fast().with_body(&body);
    /// assert_eq!((s.foot_separation_m, s.step_length_m), (0.07, 0.06));
    /// ```
    pub fn with_body(self, body: &gait_robot::WalkBody) -> WalkSettings {
        WalkSettings {
            foot_separation_m: body.foot_separation_m,
            torso_height_m: body.torso_height_m,
            com_offset_x_m: body.com_offset_x_m,
            com_offset_z_m: body.com_offset_z_m,
            zmp_offset_x_m: body.zmp_offset_x_m,
            ..self
        }
    }

    /// The preset of that name: `normal`, `fast` (NAOqi's two walks, open loop,
    /// Table 4) and the closed-loop walks by velocity `steady`, `quick`, `brisk`,
    /// `side` and `turn`.
    pub fn preset(name: &str) -> Option<WalkSettings> {
        match name {
            "normal" => Some(WalkSettings::normal()),
            "fast" => Some(WalkSettings::fast()),
            "steady" => Some(WalkSettings::steady()),
            "quick" => Some(WalkSettings::quick()),
            "brisk" => Some(WalkSettings::brisk()),
            "side" => Some(WalkSettings::side()),
            "turn" => Some(WalkSettings::turn()),
            _ => None,
        }
    }

    /// The closed loop of the walks by velocity: heading feedback (half the error a
    /// step) and B-Human's gyro balance on the support ankle and hip pitch (0.05 and
    /// 0.01 rad per rad/s, the gyro filtered 0.6 old + 0.4 new; shared/SPEC.md).
    pub fn closed_loop() -> FeedbackSettings {
        FeedbackSettings {
            heading_gain: 0.5,
            gyro_ankle_pitch: 0.05,
            gyro_hip_pitch: 0.01,
            ..FeedbackSettings::default()
        }
    }

    /// `normal`'s pace (0.10 m/s planned, 0.4 s steps) as a walk by velocity with
    /// the [`closed_loop`](Self::closed_loop) feedback.
    pub fn steady() -> WalkSettings {
        WalkSettings {
            feedback: WalkSettings::closed_loop(),
            velocity: Some(Velocity {
                forward_m_s: 0.10,
                ..Velocity::default()
            }),
            ..WalkSettings::normal()
        }
    }

    /// The fastest walk found within the servos' torque (docs/baseline.md, "The
    /// speed limit"): 0.08 m steps of 0.4 s (0.20 m/s planned), a double support of
    /// a quarter of the step and the [`SwingProfile::Cubic`] swing, closed loop.
    pub fn quick() -> WalkSettings {
        WalkSettings {
            double_support_ratio: 0.25,
            swing_profile: SwingProfile::Cubic,
            feedback: WalkSettings::closed_loop(),
            velocity: Some(Velocity {
                forward_m_s: 0.20,
                ..Velocity::default()
            }),
            ..WalkSettings::normal()
        }
    }

    /// The walk at 20 cm/s, found by a sweep (docs/baseline.md, "Faster than
    /// `quick`"): 0.24 m/s planned, 0.096 m steps of 0.4 s (`max_step_m` 0.10, past
    /// NAOqi's 0.08), the torso 2 cm lower than `normal`'s so that the legs reach the
    /// longer step, a double support of 0.15 of the step and the
    /// [`SwingProfile::Cubic`] swing, closed loop.
    pub fn brisk() -> WalkSettings {
        WalkSettings {
            crouch_m: 0.02,
            max_step_m: 0.10,
            double_support_ratio: 0.15,
            swing_profile: SwingProfile::Cubic,
            feedback: WalkSettings::closed_loop(),
            velocity: Some(Velocity {
                forward_m_s: 0.24,
                ..Velocity::default()
            }),
            ..WalkSettings::normal()
        }
    }

    /// Sideways to the left at 0.20 m/s planned (0.08 m a step of 0.4 s), closed
    /// loop, found by a sweep (docs/baseline.md, "Sideways"): the torso 1.5 cm lower
    /// than `normal`'s (the leg that steps out keeps its reach), a double support of a
    /// quarter of the step and the [`SwingProfile::Cubic`] swing. It covers about
    /// half of what it plans, 10.7 cm/s.
    pub fn side() -> WalkSettings {
        WalkSettings {
            crouch_m: 0.015,
            double_support_ratio: 0.25,
            swing_profile: SwingProfile::Cubic,
            feedback: WalkSettings::closed_loop(),
            velocity: Some(Velocity {
                left_m_s: 0.20,
                ..Velocity::default()
            }),
            ..WalkSettings::normal()
        }
    }

    /// Turning left in place at 0.6 rad/s planned (0.4 s steps), closed loop.
    pub fn turn() -> WalkSettings {
        WalkSettings {
            feedback: WalkSettings::closed_loop(),
            velocity: Some(Velocity {
                turn_rad_s: 0.6,
                ..Velocity::default()
            }),
            ..WalkSettings::normal()
        }
    }

    /// Whether the engine needs measured values each tick (stabiliser or feedback).
    pub fn needs_measured(&self) -> bool {
        self.stabilizer.enabled || self.feedback.enabled() || self.touchdown.enabled
    }

    /// Steady walking speed of the plan, m/s: one step length per step period, or
    /// the forward speed of a walk by velocity.
    ///
    /// ```
    /// use gait_walk::WalkSettings;
    /// assert!((WalkSettings::normal().expected_speed() - 0.10).abs() < 1e-12);
    /// assert!((WalkSettings::fast().expected_speed() - 0.15).abs() < 1e-12);
    /// ```
    pub fn expected_speed(&self) -> f64 {
        match self.velocity {
            Some(v) => v.forward_m_s,
            None => self.step_length_m / self.step_period_s,
        }
    }

    /// Height of the torso origin while walking, metres: `torso_height_m` less
    /// `crouch_m`.
    pub fn walk_height(&self) -> f64 {
        self.torso_height_m - self.crouch_m
    }

    /// CoM height of the pendulum, metres: the walking height plus the CoM offset.
    pub fn com_height(&self) -> f64 {
        self.walk_height() + self.com_offset_z_m
    }

    /// Preview length in control ticks.
    pub fn horizon_ticks(&self) -> usize {
        (self.preview_horizon_s / self.dt_s).round() as usize
    }

    /// Checks every field once; the error names the field and its value.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let ticks = self.dt_s / PHYSICS_STEP_S;
        // `is_nan` and `<= 0` spelled out so that NaN is refused too.
        if self.dt_s.is_nan() || self.dt_s <= 0.0 || (ticks - ticks.round()).abs() > 1e-6 {
            return Err(SettingsError::NotAMultiple {
                field: "dt_s",
                value: self.dt_s,
                of: PHYSICS_STEP_S,
            });
        }
        let dt = self.dt_s;
        // Ranges: NAOqi's min/max where it has one (data sheet §7.1) and it holds for
        // any robot, else what the sampling allows; the feet's separation and the
        // torso's height depend on the robot's legs, so the engine reports each tick
        // whether both ankles were in reach (`reachable`).
        let checks: [(&'static str, f64, f64, f64); 16] = [
            ("step_length_m", self.step_length_m, 0.001, 0.08),
            ("step_height_m", self.step_height_m, 0.005, 0.04),
            ("foot_separation_m", self.foot_separation_m, 0.02, 0.5),
            ("torso_height_m", self.torso_height_m, 0.05, 2.0),
            ("step_period_s", self.step_period_s, 4.0 * dt, 5.0),
            (
                "double_support_ratio",
                self.double_support_ratio,
                0.05,
                0.95,
            ),
            (
                "start_double_support_s",
                self.start_double_support_s,
                0.0,
                10.0,
            ),
            ("end_double_support_s", self.end_double_support_s, 0.0, 10.0),
            ("preview_horizon_s", self.preview_horizon_s, dt, 5.0),
            ("preview_q_e", self.preview_q_e, 1e-12, 1e12),
            ("preview_r", self.preview_r, 1e-15, 1e12),
            ("com_offset_x_m", self.com_offset_x_m, -0.05, 0.05),
            ("com_offset_z_m", self.com_offset_z_m, -0.15, 0.1),
            ("zmp_offset_x_m", self.zmp_offset_x_m, -0.03, 0.07),
            ("transition_s", self.transition_s, 0.0, 10.0),
            (
                "stabilizer.torso_angle_gain",
                self.stabilizer.torso_angle_gain,
                0.0,
                5.0,
            ),
        ];
        let more: [(&'static str, f64, f64, f64); 3] = [
            ("stabilizer.zmp_gain", self.stabilizer.zmp_gain, 0.0, 5.0),
            (
                "stabilizer.max_ankle_correction",
                self.stabilizer.max_ankle_correction,
                0.0,
                0.5,
            ),
            (
                "stabilizer.max_torso_shift_m",
                self.stabilizer.max_torso_shift_m,
                0.0,
                0.05,
            ),
        ];
        let f = &self.feedback;
        let t = self.step_period_s;
        let v = self.velocity.unwrap_or_default();
        let feedback: [(&'static str, f64, f64, f64); 11] = [
            ("servo_lead_s", self.servo_lead_s, 0.0, 0.2),
            ("feedback.heading_gain", f.heading_gain, 0.0, 1.0),
            (
                "feedback.max_heading_step_rad",
                f.max_heading_step_rad,
                0.0,
                0.5,
            ),
            ("feedback.gyro_filter", f.gyro_filter, 0.0, 0.99),
            ("feedback.gyro_ankle_pitch", f.gyro_ankle_pitch, -0.5, 0.5),
            ("feedback.gyro_hip_pitch", f.gyro_hip_pitch, -0.5, 0.5),
            ("feedback.gyro_ankle_roll", f.gyro_ankle_roll, -0.5, 0.5),
            ("feedback.gyro_hip_roll", f.gyro_hip_roll, -0.5, 0.5),
            // A step's share of the path: at most `max_step_m` forward and
            // sideways, and a turn of at most 0.5 rad (HULKs' largest, SPEC.md).
            (
                "velocity.forward_m_s",
                v.forward_m_s,
                -self.max_step_m / t - 1e-9,
                self.max_step_m / t + 1e-9,
            ),
            (
                "velocity.left_m_s",
                v.left_m_s,
                -self.max_step_m / t - 1e-9,
                self.max_step_m / t + 1e-9,
            ),
            ("velocity.turn_rad_s", v.turn_rad_s, -0.5 / t, 0.5 / t),
        ];
        let d = &self.touchdown;
        let touchdown: [(&'static str, f64, f64, f64); 7] = [
            ("max_step_m", self.max_step_m, 0.01, 0.12),
            ("crouch_m", self.crouch_m, 0.0, 0.1),
            ("touchdown.earliest_share", d.earliest_share, 0.0, 1.0),
            ("touchdown.load_share", d.load_share, 0.01, 1.0),
            ("touchdown.max_wait_s", d.max_wait_s, 0.0, 1.0),
            ("touchdown.sink_m_s", d.sink_m_s, 0.0, 0.5),
            ("touchdown.max_ground_m", d.max_ground_m, 0.0, 0.1),
        ];
        let all = checks
            .into_iter()
            .chain(more)
            .chain(feedback)
            .chain(touchdown);
        for (field, value, min, max) in all {
            // `!(..)` so that NaN fails too.
            if !(value >= min && value <= max) {
                return Err(SettingsError::OutOfRange {
                    field,
                    value,
                    min,
                    max,
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid_and_differ_only_in_step_length() {
        WalkSettings::normal().validate().unwrap();
        WalkSettings::fast().validate().unwrap();
        let fast = WalkSettings::fast();
        assert_eq!(
            WalkSettings {
                step_length_m: 0.04,
                ..fast
            },
            WalkSettings::normal()
        );
        assert_eq!(WalkSettings::preset("fast"), Some(WalkSettings::fast()));
        assert_eq!(WalkSettings::preset("slow"), None);
    }

    #[test]
    fn errors_name_field_and_value() {
        let s = WalkSettings {
            dt_s: 0.005,
            ..WalkSettings::normal()
        };
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("dt_s") && e.contains("0.005"), "{e}");
        let s = WalkSettings {
            step_length_m: 0.09,
            ..WalkSettings::normal()
        };
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("step_length_m") && e.contains("0.09"), "{e}");
        let s = WalkSettings {
            preview_r: f64::NAN,
            ..WalkSettings::normal()
        };
        assert!(s.validate().unwrap_err().to_string().contains("preview_r"));
    }

    #[test]
    fn toml_refuses_unknown_fields_and_fills_defaults() {
        let s: WalkSettings = toml::from_str("step_length_m = 0.05\n").unwrap();
        assert_eq!(
            s,
            WalkSettings {
                step_length_m: 0.05,
                ..WalkSettings::normal()
            }
        );
        assert!(toml::from_str::<WalkSettings>("step_lenght_m = 0.05\n").is_err());
        assert!(toml::from_str::<WalkSettings>("[stabilizer]\ngain = 1.0\n").is_err());
        let s: WalkSettings = toml::from_str("[stabilizer]\nenabled = true\n").unwrap();
        assert!(s.stabilizer.enabled);
    }
}
