//! The four force sensors (FSRs) under a foot and the paper's ZMP formula.
//!
//! Sensor numbering, as eq. 1 and 2 of the paper need it (NAOqi names in brackets):
//!
//! | f | sensor | where |
//! |---|---|---|
//! | f1 | `FrontLeft` (`LFsrFL`, `RFsrFL`) | toe, robot's left column |
//! | f2 | `FrontRight` | toe, robot's right column |
//! | f3 | `RearLeft` | heel, left column |
//! | f4 | `RearRight` | heel, right column |
//!
//! With that numbering eq. 2, `y = L((f1+f2)-(f3+f4)) / (2 sum f)`, is along the foot
//! with the front positive, and eq. 1, `x = W((f2+f4)-(f1+f3)) / (2 sum f)`, is across
//! it with the robot's **right** positive. `L` is the spacing of the sensor rows (front
//! to rear) and `W` that of the columns, so the formula is the centre of pressure of the
//! four sensor forces, measured from the centre of the sensor rectangle.

/// The four FSR forces of one foot in newtons, in the order f1..f4 of the module docs.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct FsrReading(pub [f64; 4]);

impl FsrReading {
    /// Sum of the four forces, newtons.
    pub fn total(&self) -> f64 {
        self.0.iter().sum()
    }
}

/// Positions of the four FSRs of one foot in its ankle (AnkleRoll) frame, metres,
/// `[x forward, y left]`, in the order f1..f4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FsrLayout {
    /// Sensor positions f1..f4, metres.
    pub positions: [[f64; 2]; 4],
}

impl FsrLayout {
    /// `L`: distance between the front and the rear sensor rows, metres.
    pub fn row_spacing(&self) -> f64 {
        let p = &self.positions;
        (p[0][0] + p[1][0]) / 2.0 - (p[2][0] + p[3][0]) / 2.0
    }

    /// `W`: distance between the left and the right sensor columns, metres.
    pub fn column_spacing(&self) -> f64 {
        let p = &self.positions;
        (p[0][1] + p[2][1]) / 2.0 - (p[1][1] + p[3][1]) / 2.0
    }

    /// Centre of the sensor rectangle in the ankle frame, `[x, y]`, metres: the origin of
    /// the ZMP that eq. 1-2 give.
    pub fn centre(&self) -> [f64; 2] {
        let p = &self.positions;
        let x = (p[0][0] + p[1][0] + p[2][0] + p[3][0]) / 4.0;
        let y = ((p[0][1] + p[2][1]) / 2.0 + (p[1][1] + p[3][1]) / 2.0) / 2.0;
        [x, y]
    }

    /// A point of the paper's ZMP frame (`[x across, right positive; y along, front
    /// positive]` from the sensor rectangle's centre, as [`zmp_from_fsr`] gives it) in
    /// the foot's frame (`[x forward, y left]`, from the ankle), metres.
    ///
    /// ```
    /// use gait_robot::FsrLayout;
    /// let layout = FsrLayout { positions: [[0.07, 0.03], [0.07, -0.02], [-0.03, 0.03], [-0.03, -0.02]] };
    /// // The centre is (0.02, 0.005); 1 cm to the right and 2 cm ahead of it:
    /// let p = layout.paper_to_foot([0.01, 0.02]);
    /// assert!((p[0] - 0.04).abs() < 1e-12 && (p[1] - (-0.005)).abs() < 1e-12);
    /// ```
    pub fn paper_to_foot(&self, paper: [f64; 2]) -> [f64; 2] {
        let c = self.centre();
        [c[0] + paper[1], c[1] - paper[0]]
    }
}

/// The paper's eq. 1 and 2: the ZMP of one foot from its four FSR forces.
///
/// Returns `[x, y]` in metres from the centre of the sensor rectangle, `x` across the
/// foot (robot's right positive), `y` along it (front positive); `None` when the foot
/// carries less than `min_total_n` newtons (no contact, no ZMP).
///
/// ```
/// use gait_robot::{FsrLayout, FsrReading, zmp_from_fsr};
/// let layout = FsrLayout { positions: [[0.05, 0.02], [0.05, -0.02], [-0.05, 0.02], [-0.05, -0.02]] };
/// // All the weight on the two front sensors: y = L/2 = 5 cm, x = 0.
/// let zmp = zmp_from_fsr(&FsrReading([10.0, 10.0, 0.0, 0.0]), &layout, 0.5).unwrap();
/// assert!((zmp[0] - 0.0).abs() < 1e-12 && (zmp[1] - 0.05).abs() < 1e-12);
/// // More on the right column: x > 0.
/// let zmp = zmp_from_fsr(&FsrReading([1.0, 3.0, 1.0, 3.0]), &layout, 0.5).unwrap();
/// assert!((zmp[0] - 0.01).abs() < 1e-12);
/// assert_eq!(zmp_from_fsr(&FsrReading([0.1, 0.0, 0.0, 0.0]), &layout, 0.5), None);
/// ```
pub fn zmp_from_fsr(
    reading: &FsrReading,
    layout: &FsrLayout,
    min_total_n: f64,
) -> Option<[f64; 2]> {
    let [f1, f2, f3, f4] = reading.0;
    let sum = f1 + f2 + f3 + f4;
    if sum < min_total_n {
        return None;
    }
    let w = layout.column_spacing();
    let l = layout.row_spacing();
    let x = w * ((f2 + f4) - (f1 + f3)) / (2.0 * sum);
    let y = l * ((f1 + f2) - (f3 + f4)) / (2.0 * sum);
    Some([x, y])
}

/// Splits a foot's contact force over its four sensors so that the sensors report the
/// force's centre of pressure.
///
/// `cop` is the centre of pressure of the engine's contact forces in the ankle frame
/// (`[x forward, y left]`, metres) and `total_n` their normal sum. The split is bilinear
/// over the sensor rectangle, so [`zmp_from_fsr`] gives back `cop` exactly while it lies
/// inside the rectangle; outside, the weights saturate at the nearest edge, as real
/// pads under a rigid sole do when the load moves past them.
///
/// ```
/// use gait_robot::{FsrLayout, distribute_to_fsr, zmp_from_fsr};
/// let layout = FsrLayout { positions: [[0.07, 0.03], [0.07, -0.02], [-0.03, 0.03], [-0.03, -0.02]] };
/// let r = distribute_to_fsr([0.04, 0.0], 50.0, &layout);
/// assert!((r.total() - 50.0).abs() < 1e-9);
/// let zmp = zmp_from_fsr(&r, &layout, 0.1).unwrap();
/// let c = layout.centre();
/// assert!((zmp[1] - (0.04 - c[0])).abs() < 1e-12); // along the foot
/// assert!((zmp[0] - (c[1] - 0.0)).abs() < 1e-12);  // across, right positive
/// ```
pub fn distribute_to_fsr(cop: [f64; 2], total_n: f64, layout: &FsrLayout) -> FsrReading {
    let c = layout.centre();
    let l = layout.row_spacing();
    let w = layout.column_spacing();
    // Fraction of the load on the front row and on the left column.
    let front = ((cop[0] - c[0]) / l + 0.5).clamp(0.0, 1.0);
    let left = ((cop[1] - c[1]) / w + 0.5).clamp(0.0, 1.0);
    let t = total_n.max(0.0);
    FsrReading([
        t * front * left,
        t * front * (1.0 - left),
        t * (1.0 - front) * left,
        t * (1.0 - front) * (1.0 - left),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn nao_left() -> FsrLayout {
        // Data sheet section 4.1, left foot, metres.
        FsrLayout {
            positions: [
                [0.07025, 0.0299],
                [0.07025, -0.0231],
                [-0.03025, 0.0299],
                [-0.02965, -0.0191],
            ],
        }
    }

    proptest! {
        #[test]
        fn eq_1_2_inverts_the_split_inside_the_rectangle(fx in -0.49f64..0.49, fy in -0.49f64..0.49, t in 1.0f64..100.0) {
            let layout = nao_left();
            let c = layout.centre();
            let cop = [c[0] + fx * layout.row_spacing(), c[1] + fy * layout.column_spacing()];
            let r = distribute_to_fsr(cop, t, &layout);
            prop_assert!((r.total() - t).abs() < 1e-9);
            let zmp = zmp_from_fsr(&r, &layout, 0.1).unwrap();
            prop_assert!((zmp[1] - (cop[0] - c[0])).abs() < 1e-12);
            prop_assert!((zmp[0] + (cop[1] - c[1])).abs() < 1e-12);
        }

        #[test]
        fn zmp_stays_inside_the_rectangle(f in proptest::array::uniform4(0.0f64..25.0)) {
            let layout = nao_left();
            if let Some([x, y]) = zmp_from_fsr(&FsrReading(f), &layout, 0.01) {
                prop_assert!(x.abs() <= layout.column_spacing() / 2.0 + 1e-12);
                prop_assert!(y.abs() <= layout.row_spacing() / 2.0 + 1e-12);
            }
        }
    }

    #[test]
    fn nao_spacings_match_the_data_sheet() {
        let layout = nao_left();
        assert!((layout.row_spacing() - 0.1002).abs() < 1e-6);
        assert!((layout.column_spacing() - 0.0510).abs() < 1e-6);
    }
}
