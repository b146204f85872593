//! The linear inverted pendulum as a cart on a table (Kajita et al. 2003, §II).
//!
//! With the centre of mass (CoM) kept at a constant height `z_c` the horizontal axes
//! decouple, and along each one the zero-moment point (ZMP) is
//! `p = x - (z_c / g) ẍ`. Driving the CoM jerk `u = d³x/dt³` held constant over a
//! sample `dt` gives the exact discrete system
//! `x(k+1) = A x(k) + B u(k)`, `p(k) = C x(k)` with the state `x = (x, ẋ, ẍ)`.

/// Standard gravity, m/s² (the value MuJoCo uses by default).
pub const GRAVITY: f64 = 9.81;

/// The cart-table model of one horizontal axis, sampled every `dt`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CartTable {
    /// Sample time, seconds.
    pub dt: f64,
    /// CoM height above the floor, metres.
    pub z_c: f64,
}

/// State of one axis: CoM position (m), velocity (m/s), acceleration (m/s²).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AxisState {
    /// Position, metres.
    pub pos: f64,
    /// Velocity, m/s.
    pub vel: f64,
    /// Acceleration, m/s².
    pub acc: f64,
}

impl AxisState {
    /// At rest at `pos` (metres).
    pub fn at_rest(pos: f64) -> AxisState {
        AxisState {
            pos,
            vel: 0.0,
            acc: 0.0,
        }
    }

    /// As a vector `(x, ẋ, ẍ)`.
    pub fn to_array(self) -> [f64; 3] {
        [self.pos, self.vel, self.acc]
    }
}

impl CartTable {
    /// Natural frequency `ω = sqrt(g / z_c)` of the pendulum, 1/s.
    ///
    /// ```
    /// let m = gait_walk::pendulum::CartTable { dt: 0.01, z_c: 9.81 / 36.0 };
    /// assert!((m.omega() - 6.0).abs() < 1e-12);
    /// ```
    pub fn omega(&self) -> f64 {
        (GRAVITY / self.z_c).sqrt()
    }

    /// State matrix `A` (row-major).
    pub fn a(&self) -> [[f64; 3]; 3] {
        let t = self.dt;
        [[1.0, t, t * t / 2.0], [0.0, 1.0, t], [0.0, 0.0, 1.0]]
    }

    /// Input vector `B` (jerk held over one sample).
    pub fn b(&self) -> [f64; 3] {
        let t = self.dt;
        [t * t * t / 6.0, t * t / 2.0, t]
    }

    /// Output row `C`: the ZMP of a state.
    pub fn c(&self) -> [f64; 3] {
        [1.0, 0.0, -self.z_c / GRAVITY]
    }

    /// The ZMP of a state, metres.
    ///
    /// ```
    /// use gait_walk::pendulum::{AxisState, CartTable, GRAVITY};
    /// let m = CartTable { dt: 0.01, z_c: 0.25 };
    /// let s = AxisState { pos: 0.1, vel: 0.0, acc: GRAVITY };
    /// // Accelerating forward at 1 g puts the ZMP z_c behind the CoM.
    /// assert!((m.zmp(&s) - (0.1 - 0.25)).abs() < 1e-15);
    /// ```
    pub fn zmp(&self, s: &AxisState) -> f64 {
        let c = self.c();
        c[0] * s.pos + c[2] * s.acc
    }

    /// One sample forward under the jerk `u` (m/s³).
    pub fn step(&self, s: &AxisState, u: f64) -> AxisState {
        let (a, b, x) = (self.a(), self.b(), s.to_array());
        let row = |r: usize| a[r][0] * x[0] + a[r][1] * x[1] + a[r][2] * x[2] + b[r] * u;
        AxisState {
            pos: row(0),
            vel: row(1),
            acc: row(2),
        }
    }
}
