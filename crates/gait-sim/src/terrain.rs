//! Terrain: what the robot walks on, as data.
//!
//! A [`Terrain`] is a surface (flat, a ramp, a step, seeded bumps) and an optional
//! friction. The flat floor is the robot file's own plane, untouched: a flat terrain
//! builds exactly the model of the file, so it costs the physics nothing. Any other
//! surface is added to the model through MuJoCo's model-editing API when the world is
//! built ([`Ground::build`]):
//!
//! - a **ramp** or a **step** is a profile along the walking direction x, piecewise
//!   linear, made of boxes whose top faces are its segments; the plane moves down to
//!   the profile's lowest height;
//! - **bumps** are a height field (`hfield`) of seeded random heights on a lattice,
//!   joined by the engine's triangles; the plane moves under it. (A height field
//!   sampled twice as finely, smoothed between lattice points, put 50 contacts under
//!   each sole and made a physics step 7 times as costly as on the flat floor; one
//!   sample a lattice point, 2.9 times: `cargo bench -p gait-sim --bench physics`.)
//!
//! Every terrain is flat around the start (`start_m` ahead of it is where the surface
//! begins), so the robot settles in `StandInit` on level ground. The same description
//! gives [`Ground::height_at`], the terrain's height under any point: the fall rule
//! measures the torso's height above it, and the world places the robot and the wall
//! on it. Terrain geoms are in the floor's geom group (2), so the sonars do not see them.

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_editing::MjsGeom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::SimError;

/// What the robot walks on: a surface and a friction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Terrain {
    /// A short name for reports (`ramp-up-4`). Default `flat`.
    #[serde(default = "flat_name")]
    pub name: String,
    /// One line on what it is, for reports. Default empty.
    #[serde(default)]
    pub description: String,
    /// Sliding friction coefficient of the ground. It takes precedence over the robot's
    /// own geoms' (a contact priority), so 0.3 is a slippery floor whatever the soles
    /// say. None (the default): the robot file's floor and the usual mixing (the larger
    /// of the two coefficients).
    #[serde(default)]
    pub friction: Option<f64>,
    /// The shape of the ground. Default flat.
    #[serde(default)]
    pub surface: Surface,
}

fn flat_name() -> String {
    "flat".into()
}

impl Default for Terrain {
    fn default() -> Self {
        Terrain {
            name: flat_name(),
            description: String::new(),
            friction: None,
            surface: Surface::Flat,
        }
    }
}

/// The shape of the ground. Distances in metres along the walking direction x from the
/// robot's start (its torso origin); heights from the start's floor.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Surface {
    /// The robot file's floor.
    #[default]
    Flat,
    /// A constant slope from `start_m` for `length_m`, level again after it.
    Ramp {
        /// Slope, degrees: positive climbs, negative descends. Within ±20.
        slope_deg: f64,
        /// Where the ramp begins, metres ahead of the start. At least 0.15.
        start_m: f64,
        /// Its length along x, metres. Default 4.
        #[serde(default = "default_ramp_length")]
        length_m: f64,
    },
    /// A single step: the floor is `height_m` higher (or lower, negative) from `start_m`.
    Step {
        /// Height of the step, metres: positive up, negative down. Within ±0.1.
        height_m: f64,
        /// Where the step is, metres ahead of the start. At least 0.15.
        start_m: f64,
    },
    /// Seeded random bumps: heights drawn uniformly in `[0, max_height_m]` on a square
    /// lattice of `spacing_m`, joined by triangles, from `start_m` on (rising over the
    /// first lattice cell).
    Bumps {
        /// The highest a bump can be, metres. Within (0, 0.05].
        max_height_m: f64,
        /// Where the bumps begin, metres ahead of the start. At least 0.15.
        start_m: f64,
        /// Distance between lattice points, metres. Default 0.05 (a bump a sole
        /// length apart, about a third of the NAO's sole).
        #[serde(default = "default_spacing")]
        spacing_m: f64,
        /// Seed of the heights. Default 0.
        #[serde(default)]
        seed: u64,
    },
}

fn default_ramp_length() -> f64 {
    4.0
}

fn default_spacing() -> f64 {
    0.05
}

/// The least distance from the start to where a surface begins, metres: the robot's
/// feet reach about 0.1 m ahead of its torso, and it settles on level ground.
pub const MIN_START_M: f64 = 0.15;

/// How far every terrain reaches around the start, metres: behind it (x), ahead of
/// it (x) and to each side (y). A course of a few metres stays inside.
const BEHIND_M: f64 = 1.0;
const AHEAD_M: f64 = 7.0;
const SIDE_M: f64 = 1.5;
/// Half-thickness of the profile's boxes, metres.
const SLAB_HALF_M: f64 = 0.05;
/// How far the plane sits below the lowest terrain height, metres (so that no
/// contact ever sees both the plane and a box at the same height).
const PLANE_BELOW_M: f64 = 0.02;

impl Terrain {
    /// This terrain with its bumps drawn from `seed` (so that each trial or episode
    /// walks an uneven floor of its own); any other surface as it is.
    pub fn with_bump_seed(&self, seed: u64) -> Terrain {
        let mut t = self.clone();
        if let Surface::Bumps { seed: s, .. } = &mut t.surface {
            *s = seed;
        }
        t
    }

    /// Whether this terrain is the robot file's floor as written.
    pub fn is_plain(&self) -> bool {
        matches!(self.surface, Surface::Flat) && self.friction.is_none()
    }

    /// Checks every value once; the error names the field and the value.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = SimError::config;
        if let Some(f) = self.friction
            && !(f.is_finite() && (0.01..=5.0).contains(&f))
        {
            return bad("terrain.friction", f, "must be in [0.01, 5]");
        }
        let start = |s: f64| {
            if s.is_finite() && (MIN_START_M..=2.0).contains(&s) {
                Ok(())
            } else {
                bad(
                    "terrain.surface.start_m",
                    s,
                    "must be in [0.15, 2] m: the robot settles on level ground",
                )
            }
        };
        match self.surface {
            Surface::Flat => Ok(()),
            Surface::Ramp {
                slope_deg,
                start_m,
                length_m,
            } => {
                start(start_m)?;
                if !(slope_deg.is_finite() && slope_deg.abs() <= 20.0) {
                    return bad("terrain.surface.slope_deg", slope_deg, "must be within ±20");
                }
                if !(length_m.is_finite() && length_m > 0.0 && start_m + length_m <= AHEAD_M) {
                    return bad(
                        "terrain.surface.length_m",
                        length_m,
                        "must be positive and end within 7 m of the start",
                    );
                }
                Ok(())
            }
            Surface::Step { height_m, start_m } => {
                start(start_m)?;
                if !(height_m.is_finite() && height_m.abs() <= 0.1) {
                    return bad(
                        "terrain.surface.height_m",
                        height_m,
                        "must be within ±0.1 m",
                    );
                }
                Ok(())
            }
            Surface::Bumps {
                max_height_m,
                start_m,
                spacing_m,
                ..
            } => {
                start(start_m)?;
                if !(max_height_m > 0.0 && max_height_m <= 0.05) {
                    return bad(
                        "terrain.surface.max_height_m",
                        max_height_m,
                        "must be in (0, 0.05] m",
                    );
                }
                if !(spacing_m.is_finite() && (0.02..=0.5).contains(&spacing_m)) {
                    return bad(
                        "terrain.surface.spacing_m",
                        spacing_m,
                        "must be in [0.02, 0.5] m",
                    );
                }
                Ok(())
            }
        }
    }
}

/// A terrain made concrete: its height everywhere, and the geoms that realise it.
#[derive(Debug, Clone)]
pub struct Ground {
    shape: Shape,
}

#[derive(Debug, Clone)]
enum Shape {
    Flat,
    /// Height along x: points `(x, z)` joined by straight lines (a step is two points
    /// at the same x), level before the first and after the last.
    Profile(Vec<[f64; 2]>),
    Bumps(Lattice),
}

/// Seeded heights on a lattice, each cell two triangles (as the engine's height field).
#[derive(Debug, Clone)]
struct Lattice {
    x0: f64,
    y0: f64,
    spacing: f64,
    cols: usize,
    rows: usize,
    heights: Vec<f64>,
}

impl Lattice {
    fn new(start_m: f64, spacing: f64, max: f64, seed: u64) -> Lattice {
        let cols = ((AHEAD_M - start_m) / spacing).ceil() as usize + 1;
        let rows = (2.0 * SIDE_M / spacing).ceil() as usize + 1;
        let y0 = -((rows - 1) as f64) * spacing / 2.0;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut heights: Vec<f64> = (0..rows * cols)
            .map(|_| rng.random_range(0.0..=max))
            .collect();
        // The first column is level with the floor: the bumps rise over one cell.
        for r in 0..rows {
            heights[r * cols] = 0.0;
        }
        Lattice {
            x0: start_m,
            y0,
            spacing,
            cols,
            rows,
            heights,
        }
    }

    fn height_at(&self, x: f64, y: f64) -> f64 {
        let u = (x - self.x0) / self.spacing;
        let v = (y - self.y0) / self.spacing;
        if u <= 0.0 {
            return 0.0;
        }
        let c = (u.floor() as usize).min(self.cols - 2);
        let r = (v.floor().max(0.0) as usize).min(self.rows - 2);
        let (s, t) = (
            (u - c as f64).clamp(0.0, 1.0),
            (v - r as f64).clamp(0.0, 1.0),
        );
        let h = |r: usize, c: usize| self.heights[r * self.cols + c];
        let (h00, h10, h01, h11) = (h(r, c), h(r, c + 1), h(r + 1, c), h(r + 1, c + 1));
        // Each cell is two triangles split along its (0, 0)-(1, 1) diagonal.
        if s >= t {
            h00 + s * (h10 - h00) + t * (h11 - h10)
        } else {
            h00 + t * (h01 - h00) + s * (h11 - h01)
        }
    }
}

impl Ground {
    /// The ground of `terrain` (validated by the caller).
    pub fn new(terrain: &Terrain) -> Ground {
        let shape = match terrain.surface {
            Surface::Flat => Shape::Flat,
            Surface::Ramp {
                slope_deg,
                start_m,
                length_m,
            } => {
                let rise = length_m * slope_deg.to_radians().tan();
                Shape::Profile(vec![[start_m, 0.0], [start_m + length_m, rise]])
            }
            Surface::Step { height_m, start_m } => {
                Shape::Profile(vec![[start_m, 0.0], [start_m, height_m]])
            }
            Surface::Bumps {
                max_height_m,
                start_m,
                spacing_m,
                seed,
            } => Shape::Bumps(Lattice::new(start_m, spacing_m, max_height_m, seed)),
        };
        Ground { shape }
    }

    /// The height of the ground under the point `(x, y)` of the world, metres (0 on the
    /// start's floor): the surface the engine collides with.
    pub fn height_at(&self, x: f64, y: f64) -> f64 {
        match &self.shape {
            Shape::Flat => 0.0,
            Shape::Profile(points) => profile_height(points, x),
            Shape::Bumps(lattice) => lattice.height_at(x, y),
        }
    }

    /// The ground's height along the walking line (y = 0) from `from_m` to `to_m`, as
    /// `(x, z)` points a drawing can join with straight lines, metres.
    pub fn profile(&self, from_m: f64, to_m: f64) -> Vec<[f64; 2]> {
        match &self.shape {
            Shape::Flat => vec![[from_m, 0.0], [to_m, 0.0]],
            Shape::Profile(points) => {
                let mut out = vec![[from_m, profile_height(points, from_m)]];
                out.extend(points.iter().filter(|p| p[0] > from_m && p[0] < to_m));
                out.push([to_m, profile_height(points, to_m)]);
                out
            }
            Shape::Bumps(lattice) => {
                let n = (((to_m - from_m) / (lattice.spacing / 4.0)).ceil() as usize).max(1);
                (0..=n)
                    .map(|i| {
                        let x = from_m + (to_m - from_m) * i as f64 / n as f64;
                        [x, lattice.height_at(x, 0.0)]
                    })
                    .collect()
            }
        }
    }

    /// Adds the terrain to `spec`, a robot model whose floor is the plane geom named
    /// `floor`: moves the plane under the terrain, adds the terrain's geoms (colliding
    /// and grouped as the floor), and gives every ground geom the terrain's friction.
    pub fn build(&self, terrain: &Terrain, spec: &mut MjSpec) -> Result<(), String> {
        let floor = spec
            .geom_mut("floor")
            .ok_or("no plane geom named `floor` to build the terrain on")?;
        let ground = GroundGeom {
            group: floor.group(),
            contype: floor.contype(),
            conaffinity: floor.conaffinity(),
            condim: floor.condim(),
            friction: match terrain.friction {
                Some(f) => [f, floor.friction()[1], floor.friction()[2]],
                None => *floor.friction(),
            },
            // Above the robot's geoms (0), so that the terrain's friction is the contact's.
            priority: if terrain.friction.is_some() {
                1
            } else {
                floor.priority()
            },
            rgba: *floor.rgba(),
        };
        let lowest = match &self.shape {
            Shape::Flat => 0.0,
            Shape::Profile(points) => points.iter().map(|p| p[1]).fold(0.0, f64::min),
            Shape::Bumps(_) => 0.0,
        };
        let plane_z = if matches!(self.shape, Shape::Flat) {
            0.0
        } else {
            lowest - PLANE_BELOW_M
        };
        ground.apply(floor);
        floor.with_pos([0.0, 0.0, plane_z]);
        match &self.shape {
            Shape::Flat => {}
            Shape::Profile(points) => {
                let mut nodes = vec![[-BEHIND_M, 0.0]];
                nodes.extend(points.iter().copied());
                nodes.push([AHEAD_M, points.last().expect("a profile has points")[1]]);
                for pair in nodes.windows(2) {
                    let ([xa, za], [xb, zb]) = (pair[0], pair[1]);
                    if xb - xa < 1e-9 {
                        continue; // a step's riser: the boxes on either side make it
                    }
                    let geom = spec.world_body_mut().add_geom();
                    ground.apply(geom);
                    slab(geom, [xa, za], [xb, zb], plane_z);
                }
            }
            Shape::Bumps(lattice) => {
                // The height field's samples are the lattice's points, with level
                // columns added behind it: the engine's triangles are then exactly the
                // surface `height_at` describes.
                let dx = lattice.spacing;
                let behind = ((lattice.x0 + BEHIND_M) / dx).ceil() as usize;
                let (ncol, nrow) = (behind + lattice.cols, lattice.rows);
                let (rx, ry) = ((ncol - 1) as f64 * dx / 2.0, (nrow - 1) as f64 * dx / 2.0);
                let cx = lattice.x0 - behind as f64 * dx + rx;
                // Row r is y = -ry + r dx, column c is x = cx - rx + c dx (the engine's
                // layout); elevations are fractions of the top, which the engine keeps
                // as given when they span [0, 1].
                let mut z: Vec<f64> = Vec::with_capacity(nrow * ncol);
                for r in 0..nrow {
                    z.extend(std::iter::repeat_n(0.0, behind));
                    z.extend(&lattice.heights[r * lattice.cols..(r + 1) * lattice.cols]);
                }
                let top = z.iter().copied().fold(0.0, f64::max).max(1e-6);
                let data: Vec<f32> = z.iter().map(|&h| (h / top) as f32).collect();
                let hfield = spec.add_hfield();
                hfield.set_name("terrain").map_err(|e| e.to_string())?;
                hfield.with_size([rx, ry, top, SLAB_HALF_M]);
                hfield.set_nrow(nrow as i32);
                hfield.set_ncol(ncol as i32);
                hfield.set_userdata(&data);
                let geom = spec.world_body_mut().add_geom();
                ground.apply(geom);
                geom.with_type(MjtGeomBase::mjGEOM_HFIELD)
                    .with_hfieldname("terrain")
                    .with_pos([cx, 0.0, 0.0]);
            }
        }
        Ok(())
    }
}

/// How the floor collides and looks, copied onto every geom of the terrain.
struct GroundGeom {
    group: i32,
    contype: i32,
    conaffinity: i32,
    condim: i32,
    friction: [f64; 3],
    priority: i32,
    rgba: [f32; 4],
}

impl GroundGeom {
    fn apply(&self, geom: &mut MjsGeom) {
        geom.set_group(self.group);
        geom.set_contype(self.contype);
        geom.set_conaffinity(self.conaffinity);
        geom.set_condim(self.condim);
        geom.set_priority(self.priority);
        geom.with_friction(self.friction).with_rgba(self.rgba);
    }
}

/// A box whose top face is the segment from `a` to `b` (x, z) across the terrain's
/// width, reaching down to at least `plane_z`.
fn slab(geom: &mut MjsGeom, a: [f64; 2], b: [f64; 2], plane_z: f64) {
    let (dx, dz) = (b[0] - a[0], b[1] - a[1]);
    let length = dx.hypot(dz);
    let angle = dz.atan2(dx);
    // Thick enough to reach the plane under the segment's higher end.
    let half_t = (0.5 * (a[1].max(b[1]) - plane_z) / angle.cos() + SLAB_HALF_M).max(SLAB_HALF_M);
    let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
    // The top face's normal is (-sin, 0, cos); the centre lies half a thickness below.
    let centre = [
        mid[0] + half_t * angle.sin(),
        0.0,
        mid[1] - half_t * angle.cos(),
    ];
    // A rotation of -angle about y pitches the box's x axis up by `angle`.
    let quat = [(angle / 2.0).cos(), 0.0, -(angle / 2.0).sin(), 0.0];
    geom.with_type(MjtGeomBase::mjGEOM_BOX)
        .with_size([length / 2.0, SIDE_M, half_t])
        .with_pos(centre)
        .with_quat(quat);
}

fn profile_height(points: &[[f64; 2]], x: f64) -> f64 {
    let first = points[0];
    if x < first[0] {
        return 0.0;
    }
    for pair in points.windows(2) {
        let ([xa, za], [xb, zb]) = (pair[0], pair[1]);
        if x < xb {
            return za + (zb - za) * (x - xa) / (xb - xa);
        }
    }
    points.last().expect("a profile has points")[1]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(slope_deg: f64) -> Ground {
        Ground::new(&Terrain {
            surface: Surface::Ramp {
                slope_deg,
                start_m: 0.3,
                length_m: 4.0,
            },
            ..Terrain::default()
        })
    }

    #[test]
    fn a_ramp_is_level_before_it_and_climbs_at_its_slope() {
        let g = ramp(4.0);
        assert_eq!(g.height_at(0.0, 0.0), 0.0);
        assert_eq!(g.height_at(0.3, 0.5), 0.0);
        let h = g.height_at(1.3, -0.2);
        assert!((h - 4f64.to_radians().tan()).abs() < 1e-12, "{h}");
        assert!((g.height_at(9.0, 0.0) - 4.0 * 4f64.to_radians().tan()).abs() < 1e-12);
        assert!(ramp(-4.0).height_at(1.3, 0.0) < 0.0);
    }

    #[test]
    fn a_step_changes_height_at_its_edge() {
        let g = Ground::new(&Terrain {
            surface: Surface::Step {
                height_m: -0.01,
                start_m: 0.4,
            },
            ..Terrain::default()
        });
        assert_eq!(g.height_at(0.399, 0.0), 0.0);
        assert_eq!(g.height_at(0.4, 0.0), -0.01);
        assert_eq!(g.height_at(3.0, 0.0), -0.01);
    }

    #[test]
    fn bumps_are_seeded_bounded_and_level_before_they_start() {
        let t = |seed| Terrain {
            surface: Surface::Bumps {
                max_height_m: 0.01,
                start_m: 0.2,
                spacing_m: 0.05,
                seed,
            },
            ..Terrain::default()
        };
        let (a, b, c) = (Ground::new(&t(1)), Ground::new(&t(1)), Ground::new(&t(2)));
        let mut differs = false;
        for i in 0..400 {
            let (x, y) = (0.2 + i as f64 * 0.013, -0.5 + (i % 37) as f64 * 0.027);
            let h = a.height_at(x, y);
            assert!((0.0..=0.01).contains(&h), "{h} at ({x}, {y})");
            assert_eq!(h, b.height_at(x, y));
            differs |= h != c.height_at(x, y);
        }
        assert!(differs, "another seed gives other bumps");
        assert_eq!(a.height_at(0.19, 0.1), 0.0);
    }

    #[test]
    fn bad_values_are_named() {
        let t = Terrain {
            surface: Surface::Ramp {
                slope_deg: 30.0,
                start_m: 0.3,
                length_m: 4.0,
            },
            ..Terrain::default()
        };
        let e = t.validate().unwrap_err().to_string();
        assert!(e.contains("terrain.surface.slope_deg = 30"), "{e}");
        let t = Terrain {
            friction: Some(-1.0),
            ..Terrain::default()
        };
        assert!(
            t.validate()
                .unwrap_err()
                .to_string()
                .contains("terrain.friction = -1")
        );
    }

    #[test]
    fn terrain_files_read_with_unknown_fields_refused() {
        let t: Terrain = toml::from_str(
            "name = \"ramp-up-4\"\nfriction = 0.3\n[surface]\nkind = \"ramp\"\nslope_deg = 4.0\nstart_m = 0.3\n",
        )
        .unwrap();
        assert_eq!(t.friction, Some(0.3));
        assert!(matches!(t.surface, Surface::Ramp { length_m, .. } if length_m == 4.0));
        let bad = toml::from_str::<Terrain>(
            "[surface]\nkind = \"ramp\"\nslope_deg = 4.0\nstart_m = 0.3\nslop = 1\n",
        );
        assert!(bad.unwrap_err().to_string().contains("slop"));
    }
}
