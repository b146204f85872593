//! ZMP preview control (Kajita et al. 2003, §III; the servo form with an integral of
//! the ZMP error, after Katayama et al. 1985).
//!
//! The cart-table model is augmented with the ZMP error `e = C x - p_ref`; the
//! infinite-horizon LQ problem minimising `Σ Q_e e² + R Δu²` gives, through the
//! discrete algebraic Riccati equation (DARE), the control
//!
//! `u(k) = -G_i Σ_{i≤k} e(i) - G_x x(k) - Σ_{j=1..N} G_p(j) p_ref(k+j)`,
//!
//! with `G_p(1) = -G_i`, `G_p(j) = (R + B̃ᵀPB̃)⁻¹ B̃ᵀ X(j-1)`, `X(1) = -Ãcᵀ P Ĩ`,
//! `X(j) = Ãcᵀ X(j-1)`. The DARE is solved by iterating the Riccati difference
//! equation to its fixed point: the augmented system is 4×4 and the only inverse is
//! a scalar, so no linear-algebra crate is needed.

use crate::pendulum::{AxisState, CartTable};

type M4 = [[f64; 4]; 4];

fn m4_mul(a: &M4, b: &M4) -> M4 {
    let mut m = [[0.0; 4]; 4];
    for (r, row) in m.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = (0..4).map(|k| a[r][k] * b[k][c]).sum();
        }
    }
    m
}

fn m4_t(a: &M4) -> M4 {
    let mut m = [[0.0; 4]; 4];
    for (r, row) in m.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = a[c][r];
        }
    }
    m
}

fn m4_vec(a: &M4, v: &[f64; 4]) -> [f64; 4] {
    [0, 1, 2, 3].map(|r| (0..4).map(|k| a[r][k] * v[k]).sum())
}

fn dot4(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    (0..4).map(|k| a[k] * b[k]).sum()
}

/// Gains of the preview controller for one cart-table model.
#[derive(Debug, Clone, PartialEq)]
pub struct PreviewGains {
    /// Integral gain `G_i`, m/s³ per (m·sample) of summed ZMP error.
    pub g_i: f64,
    /// State gain `G_x` on `(x, ẋ, ẍ)`, m/s³ per (m, m/s, m/s²).
    pub g_x: [f64; 3],
    /// Preview gains `G_p(1..=N)` on the future ZMP reference, m/s³ per m.
    pub g_p: Vec<f64>,
    /// Riccati iterations the DARE took to converge.
    pub iterations: usize,
}

impl PreviewGains {
    /// Computes the gains for `model`, weights `q_e` (on the ZMP error) and `r` (on
    /// the jerk increment), and a preview of `horizon` samples.
    ///
    /// Returns `None` when the Riccati iteration does not converge (only possible for
    /// non-positive weights, which the settings reject).
    ///
    /// ```
    /// use gait_walk::pendulum::CartTable;
    /// use gait_walk::preview::PreviewGains;
    /// let g = PreviewGains::new(&CartTable { dt: 0.01, z_c: 0.251 }, 1.0, 1e-6, 80).unwrap();
    /// // The first preview gain is minus the integral gain, by construction.
    /// assert_eq!(g.g_p[0], -g.g_i);
    /// assert_eq!(g.g_p.len(), 80);
    /// ```
    pub fn new(model: &CartTable, q_e: f64, r: f64, horizon: usize) -> Option<PreviewGains> {
        let (a, b, c) = (model.a(), model.b(), model.c());
        let ca = [0, 1, 2].map(|j| (0..3).map(|k| c[k] * a[k][j]).sum::<f64>());
        let cb: f64 = (0..3).map(|k| c[k] * b[k]).sum();
        let mut at: M4 = [[1.0, ca[0], ca[1], ca[2]], [0.0; 4], [0.0; 4], [0.0; 4]];
        for r in 0..3 {
            at[r + 1][1..4].copy_from_slice(&a[r]);
        }
        let bt = [cb, b[0], b[1], b[2]];
        let (p, iterations) = solve_dare(&at, &bt, q_e, r)?;
        let pb = m4_vec(&p, &bt);
        let s = r + dot4(&bt, &pb);
        // K = (B'PA) / s; B'PA = (PB)'A since P is symmetric.
        let k = [0, 1, 2, 3].map(|j| (0..4).map(|i| pb[i] * at[i][j]).sum::<f64>() / s);
        let mut ac = at;
        for (i, row) in ac.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v -= bt[i] * k[j];
            }
        }
        let act = m4_t(&ac);
        // X(1) = -Ac' P I, with I = (1, 0, 0, 0)'.
        let pi = [p[0][0], p[1][0], p[2][0], p[3][0]];
        let mut x = m4_vec(&act, &pi).map(|v| -v);
        let mut g_p = Vec::with_capacity(horizon);
        g_p.push(-k[0]);
        for _ in 1..horizon {
            g_p.push(dot4(&bt, &x) / s);
            x = m4_vec(&act, &x);
        }
        Some(PreviewGains {
            g_i: k[0],
            g_x: [k[1], k[2], k[3]],
            g_p,
            iterations,
        })
    }
}

/// Fixed point of `P = A'PA - A'PB (R + B'PB)⁻¹ B'PA + Q`, `Q = q_e I I'`.
fn solve_dare(a: &M4, b: &[f64; 4], q_e: f64, r: f64) -> Option<(M4, usize)> {
    let at = m4_t(a);
    let mut p: M4 = [[0.0; 4]; 4];
    p[0][0] = q_e;
    for it in 1..=200_000 {
        let pa = m4_mul(&p, a);
        let apa = m4_mul(&at, &pa);
        let pb = m4_vec(&p, b);
        let bpa = [0, 1, 2, 3].map(|j| (0..4).map(|i| pb[i] * a[i][j]).sum::<f64>());
        let s = r + dot4(b, &pb);
        let mut next = apa;
        let mut change: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for i in 0..4 {
            for j in 0..4 {
                next[i][j] -= bpa[i] * bpa[j] / s;
                if i == 0 && j == 0 {
                    next[i][j] += q_e;
                }
                change = change.max((next[i][j] - p[i][j]).abs());
                scale = scale.max(next[i][j].abs());
            }
        }
        if !next.iter().flatten().all(|v| v.is_finite()) {
            return None;
        }
        p = next;
        if change <= 1e-14 * scale {
            return Some((p, it));
        }
    }
    None
}

/// Preview controller of one horizontal axis: the cart-table state plus the running
/// sum of the ZMP error.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisController {
    /// The CoM state along this axis.
    pub state: AxisState,
    /// `Σ e(i)`, metres (sum over samples of the model ZMP minus the reference).
    pub error_sum: f64,
}

impl AxisController {
    /// At rest at `pos` (metres), no accumulated error.
    pub fn at_rest(pos: f64) -> AxisController {
        AxisController {
            state: AxisState::at_rest(pos),
            error_sum: 0.0,
        }
    }

    /// One sample: `p_ref_now` is the reference at this sample, `future[j-1]` the
    /// reference `j` samples ahead (at least `gains.g_p.len()` values). Returns the
    /// model ZMP at this sample, metres, and advances the state.
    pub fn update(
        &mut self,
        model: &CartTable,
        gains: &PreviewGains,
        p_ref_now: f64,
        future: &[f64],
    ) -> f64 {
        let zmp = model.zmp(&self.state);
        self.error_sum += zmp - p_ref_now;
        let x = self.state.to_array();
        let preview: f64 = gains.g_p.iter().zip(future).map(|(g, p)| g * p).sum();
        let u = -gains.g_i * self.error_sum
            - (0..3).map(|k| gains.g_x[k] * x[k]).sum::<f64>()
            - preview;
        self.state = model.step(&self.state, u);
        zmp
    }
}
