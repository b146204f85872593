//! 3D replays of a trial, viewed in a browser: the robot's own MJCF geoms (boxes,
//! capsules, cylinders, spheres) shaded, each foot's force sensors, its ZMP and the
//! support polygon, the pose target when the gait holds a pose, the ground (its
//! terrain as a grid of heights), the sonars' wall, the path, and plots of distance,
//! tilt and yaw that follow the time slider. Recorded every [`FRAME_S`] of simulated
//! time and written as one self-contained HTML file: the frames as JSON and the viewer
//! (`web/src/viewer.js` with three.js, bundled by `scripts/web.sh` at set-up), so the
//! page opens with no network.

use gait_robot::{FsrLayout, Side};
use gait_sim::World;
use gait_tasks::PoseTarget;
use serde::Serialize;

/// Simulated time between two frames, seconds (50 frames a second).
pub const FRAME_S: f64 = 0.02;

/// The viewer script: three.js and `web/src/viewer.js`, bundled by `scripts/web.sh`
/// (build.rs finds it; `make setup` writes it).
const VIEWER_JS: &str = include_str!(env!("GAITLAB_VIEWER_JS"));

/// One recorded instant. Lengths are millimetres, angles tenths of a degree,
/// quaternions `[w, x, y, z]` times 10 000, all rounded: a 5 s replay stays small.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Frame {
    /// Simulated time since the trial started, seconds.
    pub t: f64,
    /// Each of [`Replay::shapes`]' pose: x, y, z, then the quaternion, in turn.
    pub geoms: Vec<i32>,
    /// The two feet's frames (left, right), as `geoms`.
    pub feet: [[i32; 7]; 2],
    /// The force sensors' loads without noise, tenths of a newton (each foot's four
    /// in [`FootInfo::fsr_mm`]'s order).
    pub fsr: [[i32; 4]; 2],
    /// Each foot's ZMP from its force sensors, in its foot's frame (`[x forward, y
    /// left]`, tenths of a millimetre); None on a foot that carries too little.
    pub zmp: [Option<[i32; 2]>; 2],
    /// The centre of mass on the ground, `[x, y]`, and the torso's tilt and yaw:
    /// `[x mm, y mm, tilt, yaw]`, angles in tenths of a degree.
    pub body: [i32; 4],
    /// Normal force under each sole (left, right), newtons (ground truth).
    pub load_n: [f32; 2],
}

/// A geom of the robot as the page draws it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShapeMm {
    /// MuJoCo's name of its type (`box`, `capsule`, `sphere`, ...).
    pub kind: &'static str,
    /// MuJoCo's size parameters, tenths of a millimetre.
    pub size: [i32; 3],
    /// Red, green, blue, alpha in `[0, 1]`, two decimals.
    pub rgba: [f32; 4],
}

/// What the page needs of a foot, in its foot's frame (`[x forward, y left]`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FootInfo {
    /// The force sensors' positions, millimetres.
    pub fsr_mm: [[f32; 2]; 4],
    /// The sole's centre, `[x, y]`, millimetres.
    pub sole_xy_mm: [f32; 2],
    /// Height of the sole's bottom face, millimetres.
    pub sole_z_mm: f32,
    /// The sole among [`Replay::shapes`] (its first box).
    pub sole: usize,
    /// The sole's other boxes, for a sole that is the union of several (the OP3's);
    /// empty, and left out of the file, for a sole of one box.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub more: Vec<SoleBox>,
}

/// One more box of a sole made of several.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SoleBox {
    /// The box among [`Replay::shapes`].
    pub shape: usize,
    /// Its centre in the foot's frame, `[x, y]`, millimetres.
    pub xy_mm: [f32; 2],
}

/// A level-3 task's marker on the floor.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MarkerMm {
    /// Where it stands in the world, millimetres.
    pub xy_mm: [f32; 2],
    /// The heading to face there, degrees (world yaw).
    pub heading_deg: f32,
}

/// The ZMP region a pose asks for, in its foot's frame, millimetres.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TargetRegion {
    /// The pose's number.
    pub id: u8,
    /// 0 for the left foot, 1 for the right.
    pub foot: usize,
    /// `[min, max]` along x (forward), millimetres.
    pub x_mm: [f32; 2],
    /// `[min, max]` along y (left), millimetres.
    pub y_mm: [f32; 2],
}

/// A recorded trial.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Replay {
    /// The gait's name (`walker:runs/.../at-0.15`).
    pub gait: String,
    /// Where the wall's face stands along x, millimetres.
    pub wall_x_mm: i32,
    /// The terrain's name (`flat`, `ramp-up-4`).
    pub terrain: String,
    /// The terrain's heights where the robot walks; None for a flat floor.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ground: Option<GroundGrid>,
    /// The robot's geoms.
    pub shapes: Vec<ShapeMm>,
    /// The left and the right foot.
    pub feet: [FootInfo; 2],
    /// The target of a held pose.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target: Option<TargetRegion>,
    /// The marker of a level-3 task, and the heading to face there.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub marker: Option<MarkerMm>,
    /// The frames, in time order.
    pub frames: Vec<Frame>,
    /// One line on how the trial went (time to goal, fall, distance).
    pub summary: String,
    /// The robot's geoms, by MuJoCo id (not written).
    #[serde(skip)]
    geom_ids: Vec<usize>,
}

/// Terrain heights on a grid, millimetres: `z_mm[r * cols + c]` is the height at
/// `x = x0_mm + c dx_mm`, `y = y0_mm + r dy_mm`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroundGrid {
    /// The first column's x, millimetres.
    pub x0_mm: i32,
    /// The first row's y, millimetres.
    pub y0_mm: i32,
    /// Column spacing along x, millimetres.
    pub dx_mm: i32,
    /// Row spacing along y, millimetres.
    pub dy_mm: i32,
    /// Number of columns.
    pub cols: usize,
    /// Number of rows.
    pub rows: usize,
    /// The heights, row-major, millimetres.
    pub z_mm: Vec<i32>,
}

/// Where a replay's ground grid reaches: behind the start, beyond the wall and to each
/// side, millimetres; its spacing along x (a step reads as a 25 mm slope) and y.
const GROUND_BEHIND_MM: i32 = 400;
const GROUND_BEYOND_MM: i32 = 300;
const GROUND_SIDE_MM: i32 = 400;
const GROUND_DX_MM: i32 = 25;
const GROUND_DY_MM: i32 = 50;

fn ground_grid(world: &World, wall_x_mm: i32) -> Option<GroundGrid> {
    if matches!(world.config().terrain.surface, gait_sim::Surface::Flat) {
        return None;
    }
    let x0 = -GROUND_BEHIND_MM;
    let cols = ((wall_x_mm + GROUND_BEYOND_MM - x0) / GROUND_DX_MM).max(1) as usize + 1;
    let rows = (2 * GROUND_SIDE_MM / GROUND_DY_MM) as usize + 1;
    let mut z_mm = Vec::with_capacity(rows * cols);
    for r in 0..rows {
        for c in 0..cols {
            let x = (x0 + c as i32 * GROUND_DX_MM) as f64 / 1000.0;
            let y = (-GROUND_SIDE_MM + r as i32 * GROUND_DY_MM) as f64 / 1000.0;
            z_mm.push(mm(world.terrain_height(x, y)));
        }
    }
    Some(GroundGrid {
        x0_mm: x0,
        y0_mm: -GROUND_SIDE_MM,
        dx_mm: GROUND_DX_MM,
        dy_mm: GROUND_DY_MM,
        cols,
        rows,
        z_mm,
    })
}

/// A pose as the frames carry it: millimetres, the quaternion times 10 000.
fn pose_ints((p, q): gait_sim::Pose) -> [i32; 7] {
    let [x, y, z] = p.map(mm);
    let [w, qx, qy, qz] = q.map(|c| (c * 1e4).round() as i32);
    [x, y, z, w, qx, qy, qz]
}

/// Rounded to two decimals.
fn round2(v: f32) -> f32 {
    (v * 100.0).round() / 100.0
}

/// Rounded to a tenth.
fn round1(v: f64) -> f32 {
    ((v * 10.0).round() / 10.0) as f32
}

/// A point of the paper's ZMP frame (metres) in the foot's frame, millimetres.
fn foot_mm(layout: &FsrLayout, paper_m: [f64; 2]) -> [f64; 2] {
    layout.paper_to_foot(paper_m).map(|v| v * 1000.0)
}

impl Replay {
    /// An empty replay of `gait` in `world` (its wall taken from the current state).
    pub fn new(gait: &str, world: &World) -> Replay {
        let truth = world.ground_truth();
        let wall_x_mm = mm(truth.torso_pos[0] + truth.wall_distance_m);
        let geom_ids = world.robot_geoms();
        let raw = world.shapes(&geom_ids);
        let shapes = raw
            .iter()
            .map(|s| ShapeMm {
                kind: s.kind,
                size: s.size.map(|v| (v * 1e4).round() as i32),
                rgba: s.rgba.map(round2),
            })
            .collect();
        let robot = world.robot();
        let soles = world.sole_boxes();
        let shape_of = |geom: usize| {
            geom_ids
                .iter()
                .position(|&g| g == geom)
                .expect("a sole is a geom of the robot")
        };
        let feet = [0, 1].map(|k| {
            let (first, offset) = soles[k][0];
            let sole = shape_of(first);
            let more = soles[k]
                .iter()
                .skip(1)
                .map(|&(geom, pos)| SoleBox {
                    shape: shape_of(geom),
                    xy_mm: [0, 1].map(|i| round1(pos[i] * 1000.0)),
                })
                .collect();
            FootInfo {
                fsr_mm: robot.fsr[k]
                    .positions
                    .map(|p| p.map(|v| round1(v * 1000.0))),
                sole_xy_mm: [0, 1].map(|i| round1(offset[i] * 1000.0)),
                // The sole's half-thickness is its box's third size.
                sole_z_mm: round1((offset[2] - raw[sole].size[2]) * 1000.0),
                sole,
                more,
            }
        });
        Replay {
            gait: gait.to_owned(),
            wall_x_mm,
            terrain: world.config().terrain.name.clone(),
            ground: ground_grid(world, wall_x_mm),
            shapes,
            feet,
            target: None,
            marker: None,
            frames: Vec::new(),
            summary: String::new(),
            geom_ids,
        }
    }

    /// Draws `target`'s region on its foot.
    pub fn set_target(&mut self, world: &World, target: &PoseTarget) {
        let foot = match target.foot {
            Side::Left => 0,
            Side::Right => 1,
        };
        let layout = &world.robot().fsr[foot];
        let r = &target.region;
        // The paper's frame (x across to the right, y forward, cm) turned into the
        // foot's: two opposite corners, sorted.
        let a = foot_mm(layout, [r.x_cm[0] / 100.0, r.y_cm[0] / 100.0]);
        let b = foot_mm(layout, [r.x_cm[1] / 100.0, r.y_cm[1] / 100.0]);
        let span = |u: f64, v: f64| [round1(u.min(v)), round1(u.max(v))];
        self.target = Some(TargetRegion {
            id: target.id,
            foot,
            x_mm: span(a[0], b[0]),
            y_mm: span(a[1], b[1]),
        });
    }

    /// Draws a level-3 task's marker at `at` (world, metres) with the heading to face
    /// there, radians.
    pub fn set_marker(&mut self, at: [f64; 2], heading_rad: f64) {
        self.marker = Some(MarkerMm {
            xy_mm: at.map(|v| round1(v * 1000.0)),
            heading_deg: round1(heading_rad.to_degrees()),
        });
    }

    /// Records the world as it is now, at `t` seconds of the trial (skipped when the
    /// last frame is less than [`FRAME_S`] older).
    pub fn record(&mut self, world: &World, t: f64) {
        if self.frames.last().is_some_and(|f| t - f.t < FRAME_S - 1e-9) {
            return;
        }
        let truth = world.ground_truth();
        let geoms = world
            .geom_poses(&self.geom_ids)
            .into_iter()
            .flat_map(pose_ints)
            .collect();
        let (fsr, zmp) = world.fsr_truth();
        let layouts = &world.robot().fsr;
        let zmp = [0, 1]
            .map(|k| zmp[k].map(|z| foot_mm(&layouts[k], z).map(|v| (v * 10.0).round() as i32)));
        let deci = |rad: f64| (rad.to_degrees() * 10.0).round() as i32;
        self.frames.push(Frame {
            t: (t * 1e6).round() / 1e6,
            geoms,
            feet: world.foot_poses().map(pose_ints),
            fsr: fsr.map(|r| r.0.map(|n| (n * 10.0).round() as i32)),
            zmp,
            body: [
                mm(truth.com[0]),
                mm(truth.com[1]),
                deci(truth.tilt),
                deci(truth.yaw),
            ],
            load_n: truth.foot_cop.map(|c| c.map_or(0.0, |(_, n)| n as f32)),
        });
    }

    /// The replay as a self-contained HTML page.
    pub fn to_html(&self) -> String {
        let data = serde_json::to_string(self).expect("a replay serialises");
        // Inside the script element neither `</` nor `<!--` may appear: JSON has `<`
        // only inside strings, where `\u003c` reads the same.
        let data = data.replace('<', "\\u003c");
        let title = html_escape(&self.gait);
        // The data goes in once, after the title, and the viewer after it: a gait's
        // name that holds `{{DATA}}` stays a name.
        let (head, tail) = PAGE
            .split_once("{{DATA}}")
            .expect("the page has a place for its data");
        let (middle, end) = tail
            .split_once("{{VIEWER}}")
            .expect("the page has a place for its viewer");
        format!(
            "{}{data}{middle}{}{end}",
            head.replace("{{TITLE}}", &title),
            script_safe(VIEWER_JS)
        )
    }
}

fn mm(metres: f64) -> i32 {
    (metres * 1000.0).round() as i32
}

/// The element of a replay page that holds its data, as [`Replay::to_html`] opens it.
const DATA_OPEN: &str = r#"<script id="replay" type="application/json">"#;

/// The JSON text of a replay page's data, if `page` is one ([`Replay::to_html`]'s
/// inverse; the JSON writes `<` as `\u003c`, so the element's end is the first
/// `</script>` after its start).
pub fn page_data(page: &str) -> Option<&str> {
    let data = &page[page.find(DATA_OPEN)? + DATA_OPEN.len()..];
    Some(&data[..data.find("</script>")?])
}

/// Text for HTML: `&`, `<`, `>` and `"` escaped.
pub(crate) fn html_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A script that cannot end its element early: `</script` inside a string of the
/// bundle is written `<\/script`, which JavaScript reads the same.
fn script_safe(js: &str) -> String {
    js.replace("</script", "<\\/script")
}

/// The page: a bar of controls, the 3D view, the plots, then the data and the viewer.
const PAGE: &str = r###"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>gaitlab replay: {{TITLE}}</title>
<style>
  html, body { margin: 0; height: 100%; font: 14px system-ui, sans-serif; background: #f4f4f2; color: #222; }
  body { display: flex; flex-direction: column; }
  #bar { padding: 8px 12px; display: flex; gap: 12px; align-items: center; flex-wrap: wrap; }
  #bar input[type=range] { flex: 1; min-width: 200px; }
  #info { padding: 0 12px 6px; color: #555; }
  #view { flex: 1; min-height: 240px; position: relative; }
  #view canvas { display: block; cursor: grab; }
  #readout { position: absolute; left: 10px; top: 8px; background: rgba(255,255,255,0.8);
    padding: 4px 8px; border-radius: 4px; font: 12px ui-monospace, monospace; white-space: pre; }
  #legend { position: absolute; right: 10px; top: 8px; background: rgba(255,255,255,0.8);
    padding: 4px 8px; border-radius: 4px; font-size: 12px; }
  #legend span { display: inline-block; width: 10px; height: 10px; margin: 0 4px 0 8px; vertical-align: middle; }
  #plots { display: flex; height: 150px; gap: 4px; padding: 4px 8px 8px; }
  #plots canvas { flex: 1; min-width: 0; background: #fff; border: 1px solid #ddd; cursor: pointer; }
</style>
</head>
<body>
<div id="bar">
  <button id="play">pause</button>
  <input id="time" type="range" min="0" value="0" step="1">
  <span id="clock"></span>
  <label>speed <select id="speed">
    <option value="0.25">1/4</option><option value="0.5">1/2</option>
    <option value="1" selected>1</option><option value="2">2</option>
  </select></label>
  <label><input id="follow" type="checkbox" checked> follow</label>
</div>
<div id="info"></div>
<div id="view"><div id="readout"></div><div id="legend"></div></div>
<div id="plots"><canvas id="plot-distance"></canvas><canvas id="plot-tilt"></canvas><canvas id="plot-yaw"></canvas><canvas id="plot-soles"></canvas><canvas id="plot-above"></canvas></div>
<script id="replay" type="application/json">{{DATA}}</script>
<script>{{VIEWER}}</script>
</body>
</html>
"###;

#[cfg(test)]
mod tests {
    use super::*;

    fn replay(gait: &str, summary: &str) -> Replay {
        let foot = |sole| FootInfo {
            fsr_mm: [[70.0, 23.0], [70.0, -23.0], [-30.0, 23.0], [-30.0, -23.0]],
            sole_xy_mm: [27.5, 6.0],
            sole_z_mm: -45.0,
            sole,
            more: Vec::new(),
        };
        Replay {
            gait: gait.into(),
            wall_x_mm: 500,
            terrain: "flat".into(),
            ground: None,
            shapes: vec![ShapeMm {
                kind: "box",
                size: [775, 440, 100],
                rgba: [0.3, 0.3, 0.35, 1.0],
            }],
            feet: [foot(0), foot(0)],
            target: None,
            marker: None,
            frames: vec![Frame {
                t: 0.02,
                geoms: vec![0, 0, 10, 10000, 0, 0, 0],
                feet: [[0, 50, 45, 10000, 0, 0, 0], [0, -50, 45, 10000, 0, 0, 0]],
                fsr: [[65, 65, 65, 65], [65, 65, 65, 65]],
                zmp: [Some([200, 0]), None],
                body: [7, 0, 12, -3],
                load_n: [26.0, 26.0],
            }],
            summary: summary.into(),
            geom_ids: vec![0],
        }
    }

    #[test]
    fn the_page_carries_the_frames_and_escapes_the_name() {
        let page = replay("walker:<dir>", "a </script> in a summary").to_html();
        assert!(page.contains("walker:&lt;dir&gt;"));
        assert!(page.contains(r#""geoms":[0,0,10,10000,0,0,0]"#));
        assert!(page.contains(r#""zmp":[[200,0],null]"#));
        // The data element and the viewer's script end once each.
        assert_eq!(
            page.matches("</script>").count(),
            2,
            "neither the data nor the viewer ends a script early"
        );
        assert!(!page.contains("{{"));
        assert!(
            page.contains("three.js") || page.contains("WebGL"),
            "the viewer is in"
        );
    }

    #[test]
    fn a_path_with_page_syntax_in_it_stays_a_path() {
        let mut r = replay(
            "walker:runs/<!--x/{{DATA}}/{{VIEWER}}/{{TITLE}}",
            "<!-- not a comment",
        );
        r.frames.clear();
        let page = r.to_html();
        // The data holds no `<`: no comment or end tag can open inside the script.
        let data = page_data(&page).expect("the page's data element");
        assert!(!data.contains('<'), "{data}");
        let back: serde_json::Value = serde_json::from_str(data).unwrap();
        assert_eq!(
            back["gait"],
            "walker:runs/<!--x/{{DATA}}/{{VIEWER}}/{{TITLE}}"
        );
        assert!(back.get("geom_ids").is_none(), "ids stay out of the page");
        // The title is the escaped name, the data went in once.
        let title = &page[page.find("<title>").unwrap()..page.find("</title>").unwrap()];
        assert!(
            title.contains("&lt;!--x/{{DATA}}/{{VIEWER}}/{{TITLE}}"),
            "{title}"
        );
        assert_eq!(page.matches(r#""wall_x_mm":500"#).count(), 1);
    }

    #[test]
    fn a_script_end_inside_the_viewer_is_escaped() {
        assert_eq!(script_safe(r#"a="</script>""#), r#"a="<\/script>""#);
    }
}
