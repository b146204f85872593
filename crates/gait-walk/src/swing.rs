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
