//! Activation functions and the fast `tanh` they rely on.

use serde::{Deserialize, Serialize};

/// The activation applied after a dense layer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activation {
    /// Hyperbolic tangent (the paper's hidden layers), through [`fast_tanh`].
    Tanh,
    /// Rectified linear unit, `max(0, x)`.
    Relu,
    /// Logistic sigmoid `1 / (1 + e^-x)`, through [`fast_sigmoid`].
    Sigmoid,
    /// Identity (the usual Q-network output).
    Linear,
}

impl Activation {
    /// Applies the activation in place.
    pub fn apply(self, values: &mut [f32]) {
        match self {
            Activation::Tanh => values.iter_mut().for_each(|v| *v = fast_tanh(*v)),
            Activation::Relu => values.iter_mut().for_each(|v| *v = v.max(0.0)),
            Activation::Sigmoid => values.iter_mut().for_each(|v| *v = fast_sigmoid(*v)),
            Activation::Linear => {}
        }
    }

    /// Multiplies `grad` in place by the derivative, written in terms of the
    /// activation's *output* `out` (so that backpropagation keeps only outputs).
    pub fn backprop(self, out: &[f32], grad: &mut [f32]) {
        let pairs = grad.iter_mut().zip(out);
        match self {
            Activation::Tanh => pairs.for_each(|(g, y)| *g *= 1.0 - y * y),
            Activation::Relu => pairs.for_each(|(g, y)| *g = if *y > 0.0 { *g } else { 0.0 }),
            Activation::Sigmoid => pairs.for_each(|(g, y)| *g *= y * (1.0 - y)),
            Activation::Linear => {}
        }
    }
}

/// Bound beyond which `tanh` is 1 to within `f32` rounding (tanh(9) = 1 - 3e-8).
const TANH_CLAMP: f32 = 9.0;

/// `tanh(x)` in `f32`, about ten times faster than `f32::tanh` and branch-free,
/// so that the compiler vectorises it over a layer.
///
/// Method: `tanh|x| = (1 - t) / (1 + t)` with `t = e^{-2|x|} = 2^y`; `2^y` is
/// `2^k · 2^u` with `k = round(y)` put into the exponent bits and `2^u`,
/// `|u| <= 1/2`, from a degree-5 polynomial (relative error 2.0e-7).
/// Maximum absolute error against `f64::tanh`: 1.51e-7 (at x = -0.834), on a
/// grid of 2.4 million points over [-12, 12] and near 0; the test bounds it
/// by 2e-7. Beyond |x| = 9 the result is ±1, within 3e-8 of the truth.
///
/// ```
/// use gait_learn::nn::fast_tanh;
/// assert_eq!(fast_tanh(0.0), 0.0);
/// assert!((fast_tanh(0.5) - 0.5f32.tanh()).abs() < 2e-7);
/// assert_eq!(fast_tanh(-20.0), -1.0);
/// ```
#[inline]
pub fn fast_tanh(x: f32) -> f32 {
    let a = x.abs().min(TANH_CLAMP);
    // y = -2|x| / ln 2, in [-26, 0].
    let y = a * (-2.0 * std::f32::consts::LOG2_E);
    // Round to nearest with the 1.5·2^23 trick, which vectorises (f32::round
    // is a library call).
    const MAGIC: f32 = 12_582_912.0;
    let shifted = y + MAGIC;
    let u = y - (shifted - MAGIC);
    // 2^u for |u| <= 1/2 as 1 + u q(u), so that tanh(0) is exactly 0; q is
    // the degree-4 Chebyshev interpolant of (2^u - 1) / u on [-1/2, 1/2]
    // (relative error of 2^u: 2.0e-7), computed with numpy:
    // `chebinterpolate(lambda t: expm1(t / 2 * log(2)) / (t / 2), 4)`,
    // `cheb2poly`, rescaled from t = 2u to u.
    // Its constant term rounds to ln 2 in f32.
    let q = std::f32::consts::LN_2
        + u * (0.240_223_5 + u * (0.055_503_81 + u * (0.009_666_368 + u * 0.001_338_130_2)));
    let p = 1.0 + u * q;
    // 2^k from the integer k held in the low mantissa bits of `shifted`
    // (its ulp is 1): integer operations only, which vectorise, where a
    // float-to-int cast would not on baseline x86-64.
    let k_int = shifted.to_bits().wrapping_sub(MAGIC.to_bits());
    let scale = f32::from_bits(k_int.wrapping_add(127) << 23);
    let t = p * scale;
    let magnitude = (1.0 - t) / (1.0 + t);
    magnitude.copysign(x)
}

/// The logistic sigmoid as `0.5 + 0.5 tanh(x / 2)`, through [`fast_tanh`]
/// (maximum absolute error 1.01e-7, bounded by 1.3e-7 in the tests).
///
/// ```
/// use gait_learn::nn::fast_sigmoid;
/// assert_eq!(fast_sigmoid(0.0), 0.5);
/// assert!((fast_sigmoid(2.0) - 1.0 / (1.0 + (-2.0f32).exp())).abs() < 2e-7);
/// ```
#[inline]
pub fn fast_sigmoid(x: f32) -> f32 {
    0.5 + 0.5 * fast_tanh(0.5 * x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn max_error(f: impl Fn(f32) -> f32, exact: impl Fn(f64) -> f64) -> (f64, f32) {
        let mut worst = (0.0f64, 0.0f32);
        // A dense grid over [-12, 12] plus tiny values near 0.
        let grid = (-1_200_000..=1_200_000).map(|i| i as f32 * 1e-5);
        let tiny = (-1000..=1000).map(|i| i as f32 * 1e-9);
        for x in grid.chain(tiny) {
            let err = (f64::from(f(x)) - exact(f64::from(x))).abs();
            if err > worst.0 {
                worst = (err, x);
            }
        }
        worst
    }

    #[test]
    fn fast_tanh_max_error_is_below_2e_7() {
        let (err, at) = max_error(fast_tanh, f64::tanh);
        println!("fast_tanh: max error {err:e} at x = {at}");
        assert!(err < 2e-7, "max error {err:e} at x = {at}");
    }

    #[test]
    fn fast_sigmoid_max_error_is_below_1_3e_7() {
        let (err, at) = max_error(fast_sigmoid, |x| 1.0 / (1.0 + (-x).exp()));
        println!("fast_sigmoid: max error {err:e} at x = {at}");
        assert!(err < 1.3e-7, "max error {err:e} at x = {at}");
    }

    #[test]
    fn fast_tanh_is_odd_and_saturates() {
        for x in [1e-30, 0.1, 1.0, 3.0, 8.9, 9.0, 50.0, f32::MAX] {
            assert_eq!(fast_tanh(-x), -fast_tanh(x));
            assert!(fast_tanh(x) <= 1.0);
        }
        assert_eq!(fast_tanh(f32::INFINITY), 1.0);
    }
}
