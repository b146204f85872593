//! The swing foot: from where it lifted to where it lands, with a step height.
//!
//! Horizontal motion and yaw follow the minimum-jerk blend `10s³ - 15s⁴ + 6s⁵`; the
//! height is `h · 64 s³ (1 - s)³`, which peaks at `h` at mid-swing. Both have zero
//! velocity and zero acceleration at lift-off and touch-down, so the foot neither
//! scuffs off nor slaps down.

use crate::footstep::FootPlace;

/// Minimum-jerk blend of a phase `s` in `[0, 1]` (clamped outside).
///
/// ```
/// use gait_walk::swing::blend;
/// assert_eq!(blend(0.0), 0.0);
/// assert_eq!(blend(0.5), 0.5);
/// assert_eq!(blend(1.0), 1.0);
/// ```
pub fn blend(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 + s * (-15.0 + 6.0 * s))
}

/// Height of the sole above the floor at phase `s`, metres, for a step height `h`.
///
/// ```
/// use gait_walk::swing::lift;
/// assert_eq!(lift(0.02, 0.5), 0.02);
/// assert_eq!(lift(0.02, 0.0), 0.0);
/// assert_eq!(lift(0.02, 1.0), 0.0);
/// ```
pub fn lift(h: f64, s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    let b = s * (1.0 - s);
    h * 64.0 * b * b * b
}

/// The swing foot at phase `s` in `[0, 1]`: position `[x, y, z]` (metres, z above
/// the floor) and yaw (radians).
pub fn swing_foot(from: &FootPlace, to: &FootPlace, height_m: f64, s: f64) -> ([f64; 3], f64) {
    let b = blend(s);
    let x = from.x + b * (to.x - from.x);
    let y = from.y + b * (to.y - from.y);
    let yaw = from.yaw + b * (to.yaw - from.yaw);
    ([x, y, lift(height_m, s)], yaw)
}

/// How the swing foot moves from lift-off to touch-down (horizontally and in yaw,
/// and its height).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SwingProfile {
    /// [`blend`] and [`lift`]: zero speed and acceleration at both ends; the
    /// horizontal speed peaks at 1.875 times its mean (the `normal` and `fast` walks).
    #[default]
    MinimumJerk,
    /// `(1 − cos πs) / 2` horizontally, `h sin² πs` in height: zero speed at both
    /// ends (not zero acceleration), the horizontal speed peaking at π/2 = 1.571
    /// times its mean, the vertical at π h per unit of phase (3.43 h for [`lift`]).
    Sine,
    /// `3s² − 2s³` horizontally, `16 h s² (1 − s)²` in height: zero speed at both
    /// ends, the horizontal speed peaking at 1.5 times its mean, the lowest of the
    /// three, paid for with the largest acceleration at lift-off and touch-down.
    Cubic,
}

impl SwingProfile {
    /// The horizontal blend at phase `s` in `[0, 1]` (clamped).
    ///
    /// ```
    /// use gait_walk::swing::SwingProfile;
    /// for p in [SwingProfile::MinimumJerk, SwingProfile::Sine, SwingProfile::Cubic] {
    ///     assert_eq!(p.blend(0.0), 0.0);
    ///     assert!((p.blend(0.5) - 0.5).abs() < 1e-15);
    ///     assert!((p.blend(1.0) - 1.0).abs() < 1e-15);
    /// }
    /// ```
    pub fn blend(self, s: f64) -> f64 {
        let s = s.clamp(0.0, 1.0);
        match self {
            SwingProfile::MinimumJerk => blend(s),
            SwingProfile::Sine => 0.5 * (1.0 - (std::f64::consts::PI * s).cos()),
            SwingProfile::Cubic => s * s * (3.0 - 2.0 * s),
        }
    }

    /// The height at phase `s` for a step height `h`, metres (peak `h` at `s` = 0.5).
    ///
    /// ```
    /// use gait_walk::swing::SwingProfile;
    /// for p in [SwingProfile::MinimumJerk, SwingProfile::Sine, SwingProfile::Cubic] {
    ///     assert!((p.lift(0.012, 0.5) - 0.012).abs() < 1e-15);
    ///     assert_eq!(p.lift(0.012, 0.0), 0.0);
    /// }
    /// ```
    pub fn lift(self, h: f64, s: f64) -> f64 {
        let s = s.clamp(0.0, 1.0);
        match self {
            SwingProfile::MinimumJerk => lift(h, s),
            SwingProfile::Sine => h * (std::f64::consts::PI * s).sin().powi(2),
            SwingProfile::Cubic => 16.0 * h * (s * (1.0 - s)).powi(2),
        }
    }

    /// The swing foot at phase `s` in this profile, as [`swing_foot`] gives it.
    pub fn foot(self, from: &FootPlace, to: &FootPlace, height_m: f64, s: f64) -> ([f64; 3], f64) {
        if self == SwingProfile::MinimumJerk {
            return swing_foot(from, to, height_m, s);
        }
        let b = self.blend(s);
        let x = from.x + b * (to.x - from.x);
        let y = from.y + b * (to.y - from.y);
        let yaw = from.yaw + b * (to.yaw - from.yaw);
        ([x, y, self.lift(height_m, s)], yaw)
    }
}
