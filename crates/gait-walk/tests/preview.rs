//! Preview gains against an independent computation, and ZMP tracking.

use gait_walk::pendulum::CartTable;
use gait_walk::preview::{AxisController, PreviewGains};

// Reference values: a one-off python3 script (numpy 2, scipy 1.16 on the dev
// machine; scipy's `solve_discrete_are` solves the DARE by a Schur method, a
// computation independent of our Riccati iteration):
//
// ```python
// import numpy as np
// from scipy.linalg import solve_discrete_are
// dt, zc, g, qe, r, n = 0.01, 0.251, 9.81, 1.0, 1e-6, 80
// A = np.array([[1, dt, dt**2/2], [0, 1, dt], [0, 0, 1]])
// B = np.array([[dt**3/6], [dt**2/2], [dt]])
// C = np.array([[1, 0, -zc/g]])
// A1 = np.block([[np.eye(1), C @ A], [np.zeros((3, 1)), A]])
// B1 = np.vstack([C @ B, B])
// I1 = np.array([[1.0], [0], [0], [0]])
// Q1 = qe * I1 @ I1.T
// P = solve_discrete_are(A1, B1, Q1, np.array([[r]]))
// S = (r + B1.T @ P @ B1).item()
// K = (B1.T @ P @ A1) / S
// gi, gx = K[0, 0], K[0, 1:]
// Ac = A1 - B1 @ K
// X = -Ac.T @ P @ I1
// gd = [-gi]
// for j in range(1, n):
//     gd.append((B1.T @ X).item() / S)
//     X = Ac.T @ X
// print(repr(gi), [repr(v) for v in gx])
// for j in [1, 2, 5, 10, 20, 40, 80]:
//     print(j, repr(gd[j - 1]))
// ```
//
// Output (the `normal` setting: dt 0.01 s, z_c = 0.305 - 0.054 = 0.251 m, Q_e 1,
// R 1e-6, 80 samples = 0.8 s):
const G_I: f64 = 656.272360845353;
const G_X: [f64; 3] = [22881.69666829926, 4103.392887205369, 77.06626166384689];
const G_P: [(usize, f64); 7] = [
    (1, -656.272360845353),
    (2, -766.398383212254),
    (5, -1061.344470506414),
    (10, -901.3807753476746),
    (20, -462.557442550975),
    (40, -132.7972930811664),
    (80, -10.893591065040054),
];

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn gains_match_scipy_solve_discrete_are() {
    let model = CartTable {
        dt: 0.01,
        z_c: 0.251,
    };
    let g = PreviewGains::new(&model, 1.0, 1e-6, 80).expect("converges");
    assert_eq!(g.g_p.len(), 80);
    assert!(rel(g.g_i, G_I) < 1e-6, "G_i {} vs {G_I}", g.g_i);
    for (k, want) in G_X.iter().enumerate() {
        assert!(
            rel(g.g_x[k], *want) < 1e-6,
            "G_x[{k}] {} vs {want}",
            g.g_x[k]
        );
    }
    for (j, want) in G_P {
        assert!(
            rel(g.g_p[j - 1], want) < 1e-6,
            "G_p({j}) {} vs {want}",
            g.g_p[j - 1]
        );
    }
}

#[test]
fn model_zmp_follows_a_step_in_the_reference() {
    // The reference jumps by 5 cm at t = 1 s; with a 0.8 s preview the ZMP must
    // settle on it, with the CoM ending at rest above it.
    let model = CartTable {
        dt: 0.01,
        z_c: 0.251,
    };
    let g = PreviewGains::new(&model, 1.0, 1e-6, 80).unwrap();
    let p_ref = |k: usize| if k >= 100 { 0.05 } else { 0.0 };
    let mut c = AxisController::at_rest(0.0);
    let mut last = 0.0;
    for k in 0..400 {
        let future: Vec<f64> = (1..=80).map(|j| p_ref(k + j)).collect();
        last = c.update(&model, &g, p_ref(k), &future);
    }
    assert!((last - 0.05).abs() < 1e-4, "zmp {last}");
    assert!((c.state.pos - 0.05).abs() < 1e-4 && c.state.vel.abs() < 1e-3);
}
