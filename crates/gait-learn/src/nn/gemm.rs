//! The matrix product of the networks, with two kernels.
//!
//! - **fast** (the default): `matrixmultiply::sgemm`, the only unsafe code of
//!   the crate. It picks its micro-kernel when the process starts (AVX-512,
//!   AVX2 with FMA, AVX or SSE2, by what the CPU has), so its rounding, and
//!   with it every learned number, is the same only on the same kind of CPU.
//!   `sgemm` takes raw pointers and strides; this module checks every length
//!   against the shapes before calling it.
//! - **portable** ([`Kernel::Portable`], `gaitlab --deterministic`): written
//!   here, because no library states its order of summation. Each element
//!   of the product is summed in one fixed order with separate multiplies and
//!   adds (Rust never fuses them), so the result is defined by IEEE-754
//!   single precision alone and is the same on every x86-64 CPU, whatever
//!   vector width the compiler used. It is slower (see the `gemm` bench).
#![allow(unsafe_code)]

use std::sync::atomic::{AtomicBool, Ordering};

/// Which matrix kernel the networks of this process use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    /// `matrixmultiply`, dispatched on the CPU's vector features.
    Fast,
    /// The fixed-order kernel of this module: identical results on every CPU.
    Portable,
}

static PORTABLE: AtomicBool = AtomicBool::new(false);

impl Kernel {
    /// The kernel in use (set once when a program starts, by [`Kernel::select`]).
    pub fn current() -> Self {
        if PORTABLE.load(Ordering::Relaxed) {
            Self::Portable
        } else {
            Self::Fast
        }
    }

    /// Makes `self` the kernel of every network product of this process.
    /// Call it before any network is built: results mix if it changes
    /// during a run.
    pub fn select(self) {
        PORTABLE.store(self == Self::Portable, Ordering::Relaxed);
    }

    /// The kernel's name as checkpoints record it: `portable`, or `fast`
    /// followed by the micro-kernel this CPU runs (`fast-avx2+fma`, ...).
    pub fn label(self) -> String {
        match self {
            Self::Portable => "portable".into(),
            Self::Fast => format!("fast-{}", fast_features()),
        }
    }

    /// The mode part of a [`label`](Self::label): `portable` or `fast`.
    pub fn mode(label: &str) -> &str {
        label.split('-').next().unwrap_or(label)
    }
}

/// The vector features `matrixmultiply` 0.3 chooses its sgemm micro-kernel
/// by, in its own order of preference (its `sgemm_kernel.rs`).
fn fast_features() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            return "avx512f";
        }
        if std::arch::is_x86_feature_detected!("fma") && std::arch::is_x86_feature_detected!("avx2")
        {
            return "avx2+fma";
        }
        if std::arch::is_x86_feature_detected!("avx") {
            return "avx";
        }
        "sse2"
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        std::env::consts::ARCH
    }
}

/// A matrix operand: row-major data of `rows x cols`, optionally used transposed.
#[derive(Clone, Copy)]
pub(crate) struct Mat<'a> {
    pub data: &'a [f32],
    pub rows: usize,
    pub cols: usize,
    pub transposed: bool,
}

impl<'a> Mat<'a> {
    pub fn new(data: &'a [f32], rows: usize, cols: usize) -> Self {
        Self {
            data,
            rows,
            cols,
            transposed: false,
        }
    }

    pub fn t(self) -> Self {
        Self {
            transposed: !self.transposed,
            ..self
        }
    }

    /// Shape as used (after the optional transpose).
    fn shape(&self) -> (usize, usize) {
        if self.transposed {
            (self.cols, self.rows)
        } else {
            (self.rows, self.cols)
        }
    }

    /// Element `(i, j)` of the matrix as used.
    #[inline]
    fn at(&self, i: usize, j: usize) -> f32 {
        if self.transposed {
            self.data[j * self.cols + i]
        } else {
            self.data[i * self.cols + j]
        }
    }

    /// Row and column strides of the matrix as used.
    fn strides(&self) -> (isize, isize) {
        let (rs, cs) = (self.cols as isize, 1);
        if self.transposed { (cs, rs) } else { (rs, cs) }
    }
}

/// `c = a · b + beta · c`, with `c` row-major `m x n`.
///
/// Panics if a shape or a length does not match: a programming error.
pub(crate) fn gemm(a: Mat<'_>, b: Mat<'_>, beta: f32, c: &mut [f32]) {
    let (m, k) = a.shape();
    let (kb, n) = b.shape();
    assert_eq!(k, kb, "gemm: inner dimensions differ");
    assert_eq!(a.data.len(), a.rows * a.cols, "gemm: a's length");
    assert_eq!(b.data.len(), b.rows * b.cols, "gemm: b's length");
    assert_eq!(c.len(), m * n, "gemm: c's length");
    if Kernel::current() == Kernel::Portable {
        return portable(a, b, beta, c, m, k, n);
    }
    let (rsa, csa) = a.strides();
    let (rsb, csb) = b.strides();
    // SAFETY: the asserts above guarantee that a (m x k), b (k x n) and
    // c (m x n) lie inside their slices for these strides; c is borrowed
    // mutably, so it aliases neither a nor b.
    unsafe {
        matrixmultiply::sgemm(
            m,
            k,
            n,
            1.0,
            a.data.as_ptr(),
            rsa,
            csa,
            b.data.as_ptr(),
            rsb,
            csb,
            beta,
            c.as_mut_ptr(),
            n as isize,
            1,
        );
    }
}

/// The portable kernel: `c = beta · c`, then the products `a(i, p) · b(p, j)`
/// added into each element for `p = 0, 1, ..., k-1` in that order.
/// The loops are arranged so that the innermost one runs along contiguous
/// memory (the compiler vectorises across `j`, which keeps each element's
/// order); the `a · bᵀ` case sums in eight interleaved lanes, a fixed order
/// too, defined by [`dot`].
fn portable(a: Mat<'_>, b: Mat<'_>, beta: f32, c: &mut [f32], m: usize, k: usize, n: usize) {
    if beta == 0.0 {
        c.fill(0.0);
    } else if beta != 1.0 {
        c.iter_mut().for_each(|v| *v *= beta);
    }
    if !b.transposed {
        for (i, row) in c.chunks_exact_mut(n).enumerate().take(m) {
            for p in 0..k {
                let aip = a.at(i, p);
                let brow = &b.data[p * n..(p + 1) * n];
                row.iter_mut()
                    .zip(brow)
                    .for_each(|(cij, bpj)| *cij += aip * bpj);
            }
        }
    } else if !a.transposed {
        // b is stored n x k: row j of the storage is column j of b.
        for (i, row) in c.chunks_exact_mut(n).enumerate().take(m) {
            let arow = &a.data[i * k..(i + 1) * k];
            for (j, cij) in row.iter_mut().enumerate() {
                *cij += dot(arow, &b.data[j * k..(j + 1) * k]);
            }
        }
    } else {
        // Not used by the networks: the definition, added into `c` as the
        // first case does.
        for i in 0..m {
            for j in 0..n {
                for p in 0..k {
                    c[i * n + j] += a.at(i, p) * b.at(p, j);
                }
            }
        }
    }
}

/// `x · y` summed in eight lanes (lane `l` takes the elements `l, l+8, ...`),
/// the lanes then added pairwise in a fixed tree, the tail last: one order,
/// on every CPU.
fn dot(x: &[f32], y: &[f32]) -> f32 {
    let mut lanes = [0.0f32; 8];
    let (xs, ys) = (x.chunks_exact(8), y.chunks_exact(8));
    let tail: f32 = xs
        .remainder()
        .iter()
        .zip(ys.remainder())
        .fold(0.0, |s, (a, b)| s + a * b);
    for (xc, yc) in xs.zip(ys) {
        for l in 0..8 {
            lanes[l] += xc[l] * yc[l];
        }
    }
    let q = [
        lanes[0] + lanes[4],
        lanes[1] + lanes[5],
        lanes[2] + lanes[6],
        lanes[3] + lanes[7],
    ];
    ((q[0] + q[2]) + (q[1] + q[3])) + tail
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gemm_matches_the_definition_with_transposes() {
        let a: Vec<f32> = (0..6).map(|i| i as f32).collect(); // 2 x 3
        let b: Vec<f32> = (0..12).map(|i| (i as f32) * 0.5 - 2.0).collect(); // 3 x 4
        let mut c = vec![1.0; 8];
        gemm(Mat::new(&a, 2, 3), Mat::new(&b, 3, 4), 1.0, &mut c);
        for i in 0..2 {
            for j in 0..4 {
                let want: f32 = 1.0 + (0..3).map(|k| a[i * 3 + k] * b[k * 4 + j]).sum::<f32>();
                assert_eq!(c[i * 4 + j], want);
            }
        }
        // (a^T)^T · b through the transposed path gives the same product.
        let at: Vec<f32> = (0..6).map(|i| a[(i % 2) * 3 + i / 2]).collect(); // 3 x 2
        let mut c2 = vec![1.0; 8];
        gemm(Mat::new(&at, 3, 2).t(), Mat::new(&b, 3, 4), 1.0, &mut c2);
        assert_eq!(c, c2);
    }

    /// The portable kernel's definition, one element at a time, written out
    /// with no regard to speed.
    fn reference(a: Mat<'_>, b: Mat<'_>, beta: f32, c: &[f32]) -> Vec<f32> {
        let ((m, k), (_, n)) = (a.shape(), b.shape());
        let mut out = vec![0.0; m * n];
        for i in 0..m {
            for j in 0..n {
                let scaled = if beta == 0.0 {
                    0.0
                } else {
                    beta * c[i * n + j]
                };
                let sum = if b.transposed && !a.transposed {
                    let whole = k - k % 8;
                    let mut lanes = [0.0f32; 8];
                    for p in 0..whole {
                        lanes[p % 8] += a.at(i, p) * b.at(p, j);
                    }
                    let mut tail = 0.0f32;
                    for p in whole..k {
                        tail += a.at(i, p) * b.at(p, j);
                    }
                    let q: Vec<f32> = (0..4).map(|l| lanes[l] + lanes[l + 4]).collect();
                    ((q[0] + q[2]) + (q[1] + q[3])) + tail
                } else {
                    let mut sum = scaled;
                    for p in 0..k {
                        sum += a.at(i, p) * b.at(p, j);
                    }
                    out[i * n + j] = sum;
                    continue;
                };
                out[i * n + j] = scaled + sum;
            }
        }
        out
    }

    fn values(len: usize, seed: u32) -> Vec<f32> {
        // Mixed magnitudes, so that a change of summation order shows.
        (0..len)
            .map(|i| {
                let x = ((i as u32).wrapping_mul(2654435761) ^ seed) as f32 / u32::MAX as f32;
                (x - 0.5) * if i % 3 == 0 { 1e3 } else { 1e-2 }
            })
            .collect()
    }

    proptest::proptest! {
        /// Every shape and transpose the networks use, and odd ones: the
        /// portable kernel is its definition bit for bit, and near the fast one.
        #[test]
        fn the_portable_kernel_is_its_definition_and_near_the_fast_one(
            m in 1usize..40, k in 1usize..70, n in 1usize..40,
            ta: bool, tb: bool, beta_code in 0u8..3, seed: u32,
        ) {
            let beta = [0.0, 1.0, 0.5][beta_code as usize];
            let (ad, bd) = (values(m * k, seed), values(k * n, seed ^ 0x5bd1e995));
            let a = if ta { Mat::new(&ad, k, m).t() } else { Mat::new(&ad, m, k) };
            let b = if tb { Mat::new(&bd, n, k).t() } else { Mat::new(&bd, k, n) };
            let c0 = values(m * n, seed ^ 7);
            let mut portable_c = c0.clone();
            portable(a, b, beta, &mut portable_c, m, k, n);

            let want = reference(a, b, beta, &c0);
            for (got, want) in portable_c.iter().zip(&want) {
                proptest::prop_assert_eq!(got.to_bits(), want.to_bits());
            }
            let mut fast_c = c0.clone();
            gemm(a, b, beta, &mut fast_c);
            // |a|, |b|, |c| <= 500: a sum of k products of up to 2.5e5 each,
            // rounded in f32 (2^-24) in either order.
            let bound = 2.5e5 * (k as f32 + 1.0) * 1e-6;
            for (f, p) in fast_c.iter().zip(&portable_c) {
                proptest::prop_assert!((f - p).abs() <= bound, "{f} vs {p}");
            }
        }
    }
}
