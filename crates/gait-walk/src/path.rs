//! The commanded path of an omnidirectional walk: a constant velocity in the body's
//! own frame (forward, leftward, turning) integrated from a starting pose.
//!
//! A walk by velocity lands each foot where the path is at the end of its step (see
//! [`crate::footstep::FootstepPlan::omni`]); heading feedback starts a new segment at
//! the pose the path has reached, turned by the correction, so that the path stays
//! continuous in position and only its future heading changes.

use serde::{Deserialize, Serialize};

/// A velocity command in the body's frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Velocity {
    /// Forward speed, m/s.
    pub forward_m_s: f64,
    /// Leftward speed, m/s.
    pub left_m_s: f64,
    /// Turning rate, rad/s (positive: to the left).
    pub turn_rad_s: f64,
}

/// One piece of the path: from `pose` at path time `t0_s`, the velocity held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSegment {
    /// Path time the segment starts, seconds.
    pub t0_s: f64,
    /// Pose `[x, y, yaw]` at `t0_s` (metres, metres, radians; the engine's frame).
    pub pose: [f64; 3],
    /// The velocity held along it.
    pub velocity: Velocity,
}

impl PathSegment {
    /// The pose `[x, y, yaw]` at path time `t` (seconds; before `t0_s`, the start).
    ///
    /// Exact for a constant body velocity: a straight line without turning, an arc
    /// with it.
    ///
    /// ```
    /// use gait_walk::path::{PathSegment, Velocity};
    /// let quarter = PathSegment { t0_s: 0.0, pose: [0.0; 3], velocity: Velocity {
    ///     forward_m_s: 0.1, left_m_s: 0.0, turn_rad_s: std::f64::consts::FRAC_PI_2 } };
    /// let [x, y, yaw] = quarter.at(1.0);
    /// // A quarter circle of radius 0.1 / (pi / 2).
    /// let r = 0.2 / std::f64::consts::PI;
    /// assert!((x - r).abs() < 1e-12 && (y - r).abs() < 1e-12);
    /// assert!((yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    /// ```
    pub fn at(&self, t: f64) -> [f64; 3] {
        let tau = (t - self.t0_s).max(0.0);
        let v = self.velocity;
        let [x0, y0, yaw0] = self.pose;
        let dyaw = v.turn_rad_s * tau;
        // Displacement in the segment's starting frame: the integral of R(w s) v.
        let (sx, sy) = if v.turn_rad_s.abs() < 1e-9 {
            (v.forward_m_s * tau, v.left_m_s * tau)
        } else {
            let w = v.turn_rad_s;
            let (s, c) = dyaw.sin_cos();
            (
                (v.forward_m_s * s - v.left_m_s * (1.0 - c)) / w,
                (v.forward_m_s * (1.0 - c) + v.left_m_s * s) / w,
            )
        };
        let (s0, c0) = yaw0.sin_cos();
        [x0 + c0 * sx - s0 * sy, y0 + s0 * sx + c0 * sy, yaw0 + dyaw]
    }
}
