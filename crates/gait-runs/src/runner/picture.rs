//! Pictures of the robot (side and front views) as PNG, so that a person can look at a
//! pose (the paper's Table 2 and figure 16): each geom of the robot's model drawn
//! filled in its colour, far ones first, with a darker outline.
//!
//! The raster is drawn by hand (convex polygons and discs on an RGB buffer, orthographic
//! views) and encoded with the `png` crate: a plotting library would add fonts and
//! many dependencies for no text.

use std::path::Path;

use crate::runner::error::{Result, RunError};
use crate::runner::rundir::write_atomic;

const W: usize = 640;
const H: usize = 420;
/// Pixels per metre.
const SCALE: f64 = 640.0;

/// A geom of the robot where it is: its shape and its pose in the world (metres,
/// unit quaternion `[w, x, y, z]`).
pub type PlacedShape = (gait_sim::Shape, gait_sim::Pose);

struct Canvas {
    rgb: Vec<u8>,
}

impl Canvas {
    fn new() -> Canvas {
        Canvas {
            rgb: vec![255; W * H * 3],
        }
    }

    fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if (0..W as i64).contains(&x) && (0..H as i64).contains(&y) {
            let i = 3 * (y as usize * W + x as usize);
            self.rgb[i..i + 3].copy_from_slice(&c);
        }
    }

    fn dot(&mut self, x: i64, y: i64, c: [u8; 3]) {
        for dy in -1..=1 {
            for dx in -1..=1 {
                self.put(x + dx, y + dy, c);
            }
        }
    }

    fn line(&mut self, a: [f64; 2], b: [f64; 2], c: [u8; 3], thick: bool) {
        let n = ((b[0] - a[0]).abs().max((b[1] - a[1]).abs()).ceil() as usize).max(1);
        for k in 0..=n {
            let t = k as f64 / n as f64;
            let (x, y) = (
                (a[0] + t * (b[0] - a[0])).round() as i64,
                (a[1] + t * (b[1] - a[1])).round() as i64,
            );
            if thick {
                self.dot(x, y, c);
            } else {
                self.put(x, y, c);
            }
        }
    }

    /// Fills the convex polygon `p` (pixels, in order) by scanlines.
    fn polygon(&mut self, p: &[[f64; 2]], c: [u8; 3]) {
        if p.len() < 3 {
            return;
        }
        let top = p.iter().map(|q| q[1]).fold(f64::INFINITY, f64::min).floor() as i64;
        let bottom = p
            .iter()
            .map(|q| q[1])
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil() as i64;
        for y in top.max(0)..=bottom.min(H as i64 - 1) {
            let yc = y as f64 + 0.5;
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for k in 0..p.len() {
                let (a, b) = (p[k], p[(k + 1) % p.len()]);
                if (a[1] <= yc) != (b[1] <= yc) {
                    let x = a[0] + (yc - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                    lo = lo.min(x);
                    hi = hi.max(x);
                }
            }
            if lo <= hi {
                for x in lo.round() as i64..=hi.round() as i64 {
                    self.put(x, y, c);
                }
            }
        }
    }

    fn outline(&mut self, p: &[[f64; 2]], c: [u8; 3]) {
        for k in 0..p.len() {
            self.line(p[k], p[(k + 1) % p.len()], c, false);
        }
    }
}

/// `v` turned by the unit quaternion `q = [w, x, y, z]`.
fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let [w, x, y, z] = q;
    // v + 2 w (u × v) + 2 u × (u × v), u = (x, y, z).
    let u = [x, y, z];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let t = cross(u, v).map(|c| 2.0 * c);
    let s = cross(u, t);
    [0, 1, 2].map(|i| v[i] + w * t[i] + s[i])
}

/// The convex hull of `p` (Andrew's monotone chain), counter-clockwise.
fn hull(mut p: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    if p.len() < 3 {
        return p;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(2 * p.len());
    // The lower chain left to right, then the upper one right to left.
    let reversed: Vec<[f64; 2]> = p.iter().rev().copied().collect();
    for points in [&p, &reversed] {
        let start = out.len();
        for &q in points {
            while out.len() >= start + 2 && cross(out[out.len() - 2], out[out.len() - 1], q) <= 0.0
            {
                out.pop();
            }
            out.push(q);
        }
        out.pop();
    }
    out
}

/// Points on a geom's surface whose projections' hull is its outline in an orthographic
/// view (boxes: the corners; capsules and cylinders: rings at both ends; spheres and
/// ellipsoids: rings along the three axes).
fn outline_points((shape, (pos, quat)): &PlacedShape) -> Vec<[f64; 3]> {
    let [a, b, c] = shape.size;
    let mut local = Vec::new();
    let ring = |local: &mut Vec<[f64; 3]>, z: f64, r: f64| {
        for k in 0..16 {
            let t = k as f64 * std::f64::consts::TAU / 16.0;
            local.push([r * t.cos(), r * t.sin(), z]);
        }
    };
    match shape.kind {
        "box" => {
            for k in 0..8 {
                let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                local.push([s(1) * a, s(2) * b, s(4) * c]);
            }
        }
        "capsule" => {
            // A capsule is its segment swept by a sphere: rings at each end and across.
            for z in [-b, b] {
                ring(&mut local, z, a);
                for k in 0..16 {
                    let t = k as f64 * std::f64::consts::TAU / 16.0;
                    local.push([a * t.cos(), 0.0, z + a * t.sin()]);
                    local.push([0.0, a * t.cos(), z + a * t.sin()]);
                }
            }
        }
        "cylinder" => {
            ring(&mut local, -b, a);
            ring(&mut local, b, a);
        }
        "sphere" | "ellipsoid" => {
            let (rx, ry, rz) = if shape.kind == "sphere" {
                (a, a, a)
            } else {
                (a, b, c)
            };
            for k in 0..24 {
                let t = k as f64 * std::f64::consts::TAU / 24.0;
                let (co, si) = (t.cos(), t.sin());
                local.push([rx * co, ry * si, 0.0]);
                local.push([rx * co, 0.0, rz * si]);
                local.push([0.0, ry * co, rz * si]);
            }
        }
        // A mesh's vertices are not read: its size box stands in.
        _ => {
            for k in 0..8 {
                let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                local.push([
                    s(1) * a.max(0.005),
                    s(2) * b.max(0.005),
                    s(4) * c.max(0.005),
                ]);
            }
        }
    }
    local
        .into_iter()
        .map(|v| {
            let r = rotate(*quat, v);
            [pos[0] + r[0], pos[1] + r[1], pos[2] + r[2]]
        })
        .collect()
}

/// Draws the robot's geoms seen from its right side (x to the right, z up) on the left
/// half and from the front (as a viewer facing the robot sees it: the robot's left on
/// the picture's right) on the right half, each filled in its colour, nearer ones over
/// farther ones. `mark` is an optional point (e.g. the centre of pressure) drawn red.
pub fn write_png(path: &Path, shapes: &[PlacedShape], mark: Option<[f64; 3]>) -> Result<()> {
    let mut c = Canvas::new();
    let floor = H as f64 - 20.0;
    // Each view: its projection, and the depth of a point (larger is farther).
    let side = |p: [f64; 3]| [W as f64 * 0.25 + SCALE * p[0], floor - SCALE * p[2]];
    let front = |p: [f64; 3]| [W as f64 * 0.75 + SCALE * p[1], floor - SCALE * p[2]];
    let side_depth = |p: [f64; 3]| p[1];
    let front_depth = |p: [f64; 3]| -p[0];
    for (x0, x1) in [
        (10.0, W as f64 / 2.0 - 10.0),
        (W as f64 / 2.0 + 10.0, W as f64 - 10.0),
    ] {
        c.line([x0, floor + 2.0], [x1, floor + 2.0], [150, 150, 150], true);
    }
    let outlines: Vec<Vec<[f64; 3]>> = shapes.iter().map(outline_points).collect();
    type View<'a> = (
        &'a dyn Fn([f64; 3]) -> [f64; 2],
        &'a dyn Fn([f64; 3]) -> f64,
    );
    let views: [View; 2] = [(&side, &side_depth), (&front, &front_depth)];
    for (project, depth) in views {
        let mut order: Vec<usize> = (0..shapes.len()).collect();
        let centre_depth = |k: usize| depth(shapes[k].1.0);
        order.sort_by(|&a, &b| centre_depth(b).total_cmp(&centre_depth(a)));
        for k in order {
            let [r, g, b, _] = shapes[k].0.rgba;
            let fill = [r, g, b].map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
            let edge = fill.map(|v| (f32::from(v) * 0.55) as u8);
            let polygon = hull(outlines[k].iter().map(|&p| project(p)).collect());
            c.polygon(&polygon, fill);
            c.outline(&polygon, edge);
        }
    }
    if let Some(m) = mark {
        for view in [side(m), front(m)] {
            for r in -3..=3 {
                c.dot(view[0] as i64 + r, view[1] as i64, [220, 30, 30]);
                c.dot(view[0] as i64, view[1] as i64 + r, [220, 30, 30]);
            }
        }
    }
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, W as u32, H as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let encode = |what: &'static str| {
            move |source| RunError::Encode {
                what,
                path: path.to_owned(),
                source,
            }
        };
        let mut writer = enc.write_header().map_err(encode("PNG header"))?;
        writer
            .write_image_data(&c.rgb)
            .map_err(encode("PNG data"))?;
    }
    write_atomic(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quarter_turn_about_z_takes_x_to_y() {
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let v = rotate([h, 0.0, 0.0, h], [1.0, 0.0, 0.0]);
        assert!((v[0]).abs() < 1e-12 && (v[1] - 1.0).abs() < 1e-12 && v[2].abs() < 1e-12);
    }

    #[test]
    fn the_hull_keeps_the_corners_and_drops_the_inside() {
        let h = hull(vec![
            [0.0, 0.0],
            [2.0, 0.0],
            [1.0, 1.0],
            [2.0, 2.0],
            [0.0, 2.0],
        ]);
        assert_eq!(h.len(), 4, "{h:?}");
        assert!(!h.contains(&[1.0, 1.0]));
    }

    #[test]
    fn a_filled_box_covers_its_projection() {
        let mut c = Canvas::new();
        c.polygon(
            &[[10.0, 10.0], [20.0, 10.0], [20.0, 20.0], [10.0, 20.0]],
            [0, 0, 0],
        );
        let at = |x: usize, y: usize| c.rgb[3 * (y * W + x)];
        assert_eq!(at(15, 15), 0, "inside is filled");
        assert_eq!(at(30, 15), 255, "outside is not");
    }
}
