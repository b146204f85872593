//! Stick-figure pictures of the robot (side and front views) as PNG, so that a person
//! can look at a pose (the paper's Table 2 and figure 16).
//!
//! The raster is drawn by hand (a few lines on an RGB buffer) and encoded with the
//! `png` crate: a plotting library would add fonts and many dependencies for no text.

use std::path::Path;

use crate::error::{Result, RunError};
use crate::rundir::write_atomic;

const W: usize = 640;
const H: usize = 420;
/// Pixels per metre.
const SCALE: f64 = 640.0;

struct Canvas {
    rgb: Vec<u8>,
}

impl Canvas {
    fn new() -> Canvas {
        Canvas {
            rgb: vec![255; W * H * 3],
        }
    }

    fn dot(&mut self, x: i64, y: i64, c: [u8; 3]) {
        for dy in -1..=1 {
            for dx in -1..=1 {
                let (px, py) = (x + dx, y + dy);
                if (0..W as i64).contains(&px) && (0..H as i64).contains(&py) {
                    let i = 3 * (py as usize * W + px as usize);
                    self.rgb[i..i + 3].copy_from_slice(&c);
                }
            }
        }
    }

    fn line(&mut self, a: [f64; 2], b: [f64; 2], c: [u8; 3]) {
        let n = ((b[0] - a[0]).abs().max((b[1] - a[1]).abs()).ceil() as usize).max(1);
        for k in 0..=n {
            let t = k as f64 / n as f64;
            self.dot(
                (a[0] + t * (b[0] - a[0])).round() as i64,
                (a[1] + t * (b[1] - a[1])).round() as i64,
                c,
            );
        }
    }
}

/// Draws `segments` (world frame, metres) seen from the side (x to the right, z up)
/// on the left half and from the front (as a viewer facing the robot sees it: the
/// robot's left on the picture's right) on the right half. `mark` is an optional
/// point (e.g. the centre of pressure) drawn red.
pub fn write_png(path: &Path, segments: &[[[f64; 3]; 2]], mark: Option<[f64; 3]>) -> Result<()> {
    let mut c = Canvas::new();
    let floor = H as f64 - 20.0;
    let side = |p: [f64; 3]| [W as f64 * 0.25 + SCALE * p[0], floor - SCALE * p[2]];
    let front = |p: [f64; 3]| [W as f64 * 0.75 - SCALE * p[1], floor - SCALE * p[2]];
    c.line(
        [10.0, floor + 2.0],
        [W as f64 / 2.0 - 10.0, floor + 2.0],
        [150, 150, 150],
    );
    c.line(
        [W as f64 / 2.0 + 10.0, floor + 2.0],
        [W as f64 - 10.0, floor + 2.0],
        [150, 150, 150],
    );
    for s in segments {
        c.line(side(s[0]), side(s[1]), [40, 40, 60]);
        c.line(front(s[0]), front(s[1]), [40, 40, 60]);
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
