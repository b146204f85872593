//! A light stabiliser from the foot sensors and the inertial unit (off by default).
//!
//! Two corrections on top of the planned motion, both proportional and clamped:
//!
//! - **Ankle from torso tilt.** If the torso leans by `θ` (about x or y, world axes,
//!   right-hand rule: positive `TorsoAngleY` = leaning forward), the ankles of the
//!   feet on the floor are turned by `k θ`: with the sole flat, that turns the legs
//!   back by `k θ` and pushes the body upright.
//! - **Torso from ZMP error.** The measured ZMP (force-weighted over the feet in
//!   contact) minus the model ZMP, times a gain, shifts the torso towards the
//!   measured ZMP. Moving the CoM towards a ZMP that runs ahead accelerates the body
//!   that way, which pulls the ZMP back (`p = x - ẍ/ω²`): the sign of the ZMP
//!   feedback of Kajita et al. 2010 ("Biped walking stabilization based on linear
//!   inverted pendulum tracking", IROS), here as a proportional position shift
//!   rather than their velocity law.
//!
//! This is not tuned on a robot; it is here so the integrator can try it, and it is
//! documented as such in `docs/baseline.md`.

use crate::frame::Pose;
use crate::settings::StabilizerSettings;

/// The centre of pressure of one foot as its FSRs measure it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootPressure {
    /// Centre of pressure in the foot's ankle frame, `[x forward, y left]`, metres.
    /// (From `gait_robot::zmp_from_fsr`'s `[across, along]`: `x = centre_x + along`,
    /// `y = centre_y - across`, with the layout's centre.)
    pub cop: [f64; 2],
    /// Total normal force on the foot, newtons.
    pub force_n: f64,
}

/// Measured values for one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measured {
    /// Torso roll from the inertial unit (`TorsoAngleX`), radians.
    pub torso_angle_x: f64,
    /// Torso pitch from the inertial unit (`TorsoAngleY`), radians, forward positive.
    pub torso_angle_y: f64,
    /// Left and right foot pressure; `None` for a foot off the floor.
    pub feet: [Option<FootPressure>; 2],
    /// Torso yaw from the inertial unit since the start heading, radians (positive:
    /// turned left). Read by the heading feedback.
    pub yaw: f64,
    /// Angular velocity of the torso in its own frame from the gyro, rad/s (x: rolling
    /// to the right positive, y: pitching forward positive). Read by the gyro balance.
    pub gyro: [f64; 3],
    /// The joint encoders, radians, when given: the FSR timing's ground height
    /// ([`crate::touchdown`]) reads the legs from them.
    pub joints: Option<gait_robot::Joints<f64>>,
}

/// What the stabiliser changes this tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Correction {
    /// Torso shift in the world frame, `[x, y]`, metres.
    pub torso_shift: [f64; 2],
    /// Added to AnklePitch of each foot on the floor, radians.
    pub ankle_pitch: f64,
    /// Added to AnkleRoll of each foot on the floor, radians.
    pub ankle_roll: f64,
}

/// The force-weighted ZMP of the feet in contact, world `[x, y]` metres; `ankles`
/// are the planned ankle poses (world). `None` when no foot carries weight.
pub fn measured_zmp(measured: &Measured, ankles: &[Pose; 2]) -> Option<[f64; 2]> {
    let mut sum = [0.0; 2];
    let mut total = 0.0;
    for (foot, ankle) in measured.feet.iter().zip(ankles) {
        let Some(p) = foot.filter(|p| p.force_n > 0.0) else {
            continue;
        };
        let w = ankle.compose(&Pose {
            position: [p.cop[0], p.cop[1], 0.0],
            ..Pose::IDENTITY
        });
        sum[0] += p.force_n * w.position[0];
        sum[1] += p.force_n * w.position[1];
        total += p.force_n;
    }
    (total > 0.0).then(|| [sum[0] / total, sum[1] / total])
}

/// The correction for one tick (all zero when the stabiliser is disabled).
///
/// ```
/// use gait_walk::stabilizer::{correction, Measured};
/// use gait_walk::{frame::Pose, StabilizerSettings};
/// let s = StabilizerSettings { enabled: true, ..Default::default() };
/// let m = Measured { torso_angle_y: 0.1, ..Default::default() };
/// let c = correction(&s, &m, &[Pose::IDENTITY; 2], [0.0, 0.0]);
/// assert!((c.ankle_pitch - 0.03).abs() < 1e-15);
/// assert_eq!(c.torso_shift, [0.0, 0.0]); // no foot pressure given
/// ```
pub fn correction(
    settings: &StabilizerSettings,
    measured: &Measured,
    ankles: &[Pose; 2],
    zmp_model: [f64; 2],
) -> Correction {
    if !settings.enabled {
        return Correction::default();
    }
    let clamp = |v: f64, m: f64| v.clamp(-m, m);
    let a = settings.max_ankle_correction;
    let mut c = Correction {
        ankle_pitch: clamp(settings.torso_angle_gain * measured.torso_angle_y, a),
        ankle_roll: clamp(settings.torso_angle_gain * measured.torso_angle_x, a),
        ..Correction::default()
    };
    if let Some(z) = measured_zmp(measured, ankles) {
        let m = settings.max_torso_shift_m;
        c.torso_shift = [0, 1].map(|k| clamp(settings.zmp_gain * (z[k] - zmp_model[k]), m));
    }
    c
}
