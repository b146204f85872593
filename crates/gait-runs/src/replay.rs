//! 3D replays of a trial, viewed in a browser: the robot's skeleton (each body's
//! origin joined to its parent's, and the soles), the ground (its terrain as a grid of
//! heights) and the sonars' wall,
//! recorded every [`FRAME_S`] of simulated time and written as one self-contained
//! HTML file (the frames as JSON, a small canvas renderer, no network access).

use gait_sim::World;
use serde::Serialize;

/// Simulated time between two frames, seconds (50 frames a second).
pub const FRAME_S: f64 = 0.02;

/// One recorded instant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Frame {
    /// Simulated time since the trial started, seconds.
    pub t: f64,
    /// The skeleton's segments in the world frame, millimetres (rounded).
    pub segments: Vec<[[i32; 3]; 2]>,
    /// Normal force under each sole (left, right), newtons (ground truth).
    pub load_n: [f32; 2],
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
    /// The frames, in time order.
    pub frames: Vec<Frame>,
    /// One line on how the trial went (time to goal, fall, distance).
    pub summary: String,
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

impl Replay {
    /// An empty replay of `gait` in `world` (its wall taken from the current state).
    pub fn new(gait: &str, world: &World) -> Replay {
        let truth = world.ground_truth();
        let wall_x_mm = mm(truth.torso_pos[0] + truth.wall_distance_m);
        Replay {
            gait: gait.to_owned(),
            wall_x_mm,
            terrain: world.config().terrain.name.clone(),
            ground: ground_grid(world, wall_x_mm),
            frames: Vec::new(),
            summary: String::new(),
        }
    }

    /// Records the world as it is now, at `t` seconds of the trial (skipped when the
    /// last frame is less than [`FRAME_S`] older).
    pub fn record(&mut self, world: &World, t: f64) {
        if self.frames.last().is_some_and(|f| t - f.t < FRAME_S - 1e-9) {
            return;
        }
        let truth = world.ground_truth();
        let segments = world
            .skeleton()
            .iter()
            .map(|s| s.map(|p| p.map(mm)))
            .collect();
        let load_n = truth.foot_cop.map(|c| c.map_or(0.0, |(_, n)| n as f32));
        self.frames.push(Frame {
            t: (t * 1e6).round() / 1e6,
            segments,
            load_n,
        });
    }

    /// The replay as a self-contained HTML page.
    pub fn to_html(&self) -> String {
        let data = serde_json::to_string(self).expect("a replay serialises");
        // Inside the script element neither `</` nor `<!--` may appear: JSON has `<`
        // only inside strings, where `\u003c` reads the same.
        let data = data.replace('<', "\\u003c");
        let title = html_escape(&self.gait);
        // The data goes in once, after the title: a gait's name that holds `{{DATA}}`
        // stays a name.
        let (head, tail) = PAGE
            .split_once("{{DATA}}")
            .expect("the page has a place for its data");
        format!("{}{data}{tail}", head.replace("{{TITLE}}", &title))
    }
}

fn mm(metres: f64) -> i32 {
    (metres * 1000.0).round() as i32
}

fn html_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The viewer: a perspective projection of line segments on a canvas, written for
/// this page (drag to turn the camera, wheel to zoom, space to play or pause).
const PAGE: &str = r###"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>gaitlab replay: {{TITLE}}</title>
<style>
  body { margin: 0; font: 14px sans-serif; background: #f4f4f2; color: #222; }
  #bar { padding: 8px 12px; display: flex; gap: 12px; align-items: center; flex-wrap: wrap; }
  #bar input[type=range] { flex: 1; min-width: 200px; }
  canvas { display: block; width: 100vw; height: calc(100vh - 80px); cursor: grab; }
  #info { padding: 0 12px 6px; color: #555; }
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
</div>
<div id="info"></div>
<canvas id="view"></canvas>
<script id="replay" type="application/json">{{DATA}}</script>
<script>
"use strict";
const replay = JSON.parse(document.getElementById("replay").textContent);
const frames = replay.frames;
const canvas = document.getElementById("view");
const ctx = canvas.getContext("2d");
const slider = document.getElementById("time");
const clock = document.getElementById("clock");
const playButton = document.getElementById("play");
document.getElementById("info").textContent =
  replay.gait + " on " + replay.terrain + " - " + replay.summary +
  " - drag to turn, wheel to zoom, space to pause";
const ground = replay.ground || null;
// The terrain's height under (x, y), millimetres: bilinear between grid points.
function hz(x, y) {
  if (!ground) return 0;
  const g = ground;
  const u = Math.max(0, Math.min(g.cols - 1.001, (x - g.x0_mm) / g.dx_mm));
  const v = Math.max(0, Math.min(g.rows - 1.001, (y - g.y0_mm) / g.dy_mm));
  const c = Math.floor(u), r = Math.floor(v), s = u - c, t = v - r;
  const z = (rr, cc) => g.z_mm[rr * g.cols + cc];
  return (1 - t) * ((1 - s) * z(r, c) + s * z(r, c + 1)) +
         t * ((1 - s) * z(r + 1, c) + s * z(r + 1, c + 1));
}
// A line on the ground from (x0, y0) to (x1, y1), following the terrain every 25 mm.
function groundLine(x0, y0, x1, y1, c, w, h) {
  const n = ground ? Math.max(1, Math.ceil(Math.hypot(x1 - x0, y1 - y0) / 25)) : 1;
  let p = [x0, y0, hz(x0, y0)];
  for (let k = 1; k <= n; k++) {
    const x = x0 + (x1 - x0) * k / n, y = y0 + (y1 - y0) * k / n, q = [x, y, hz(x, y)];
    line(p, q, c, w, h); p = q;
  }
}
slider.max = Math.max(frames.length - 1, 0);
let azimuth = -0.9, elevation = 0.35, distance = 900, index = 0, playing = true;
let last = null, speed = 1, clockT = 0;
const endT = frames.length ? frames[frames.length - 1].t : 0;

function centre(f) {
  // Follow the robot: the mean of its segment ends, on the floor.
  let x = 0, y = 0, n = 0;
  for (const s of f.segments) for (const p of s) { x += p[0]; y += p[1]; n++; }
  return n ? [x / n, y / n, hz(x / n, y / n) + 150] : [0, 0, 150];
}
function project(p, c, w, h) {
  const dx = p[0] - c[0], dy = p[1] - c[1], dz = p[2] - c[2];
  const ca = Math.cos(azimuth), sa = Math.sin(azimuth);
  const ce = Math.cos(elevation), se = Math.sin(elevation);
  const x1 = ca * dx + sa * dy, y1 = -sa * dx + ca * dy;
  const depth = ce * x1 - se * dz + distance, up = se * x1 + ce * dz;
  const f = Math.min(w, h) * 1.2 / depth;
  return [w / 2 - f * y1, h / 2 - f * up, depth];
}
function line(a, b, c, w, h) {
  const p = project(a, c, w, h), q = project(b, c, w, h);
  // Segments that reach behind the camera's near plane (5 cm) are left out.
  if (p[2] < 50 || q[2] < 50) return;
  ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]);
}
function draw() {
  const w = canvas.width = canvas.clientWidth * devicePixelRatio;
  const h = canvas.height = canvas.clientHeight * devicePixelRatio;
  ctx.clearRect(0, 0, w, h);
  if (!frames.length) return;
  const f = frames[index], c = centre(f);
  // Floor grid, 5 cm squares, around the robot.
  ctx.beginPath(); ctx.strokeStyle = "#d3d3cf"; ctx.lineWidth = 1;
  const gx = Math.round(c[0] / 50) * 50, gy = Math.round(c[1] / 50) * 50;
  for (let k = -8; k <= 8; k++) {
    groundLine(gx + 50 * k, gy - 400, gx + 50 * k, gy + 400, c, w, h);
    groundLine(gx - 400, gy + 50 * k, gx + 400, gy + 50 * k, c, w, h);
  }
  ctx.stroke();
  // The start line (x = 0) and the wall face, standing on the ground.
  ctx.beginPath(); ctx.strokeStyle = "#7aa37a"; ctx.lineWidth = 2 * devicePixelRatio;
  groundLine(0, gy - 400, 0, gy + 400, c, w, h); ctx.stroke();
  ctx.beginPath(); ctx.strokeStyle = "#b0a090";
  const wx = replay.wall_x_mm, wz = hz(wx, 0);
  for (const z of [0, 300, 600]) line([wx, gy - 400, wz + z], [wx, gy + 400, wz + z], c, w, h);
  for (const y of [-400, 0, 400]) line([wx, gy + y, wz], [wx, gy + y, wz + 600], c, w, h);
  ctx.stroke();
  // The robot.
  ctx.beginPath(); ctx.strokeStyle = "#23233a"; ctx.lineWidth = 3 * devicePixelRatio;
  ctx.lineCap = "round";
  for (const s of f.segments) line(s[0], s[1], c, w, h);
  ctx.stroke();
  clock.textContent = f.t.toFixed(2) + " s   load L " + f.load_n[0].toFixed(0) +
    " N, R " + f.load_n[1].toFixed(0) + " N";
  slider.value = index;
}
function tick(now) {
  if (playing && frames.length > 1) {
    if (last !== null) {
      // A clock of its own: frame times are only where the clock is read.
      clockT += speed * (now - last) / 1000;
      if (clockT > endT + 0.5) { clockT = 0; index = 0; }  // hold the last frame 0.5 s
      while (index < frames.length - 1 && frames[index + 1].t <= clockT) index++;
    }
    last = now;
    draw();
  } else {
    last = null;
  }
  requestAnimationFrame(tick);
}
function setPlaying(on) { playing = on; playButton.textContent = on ? "pause" : "play"; }
playButton.onclick = () => { setPlaying(!playing); playButton.blur(); };
slider.oninput = () => {
  index = +slider.value; clockT = frames[index].t; setPlaying(false); draw();
};
document.getElementById("speed").onchange = e => { speed = +e.target.value; };
document.addEventListener("keydown", e => {
  if (e.key === " ") { setPlaying(!playing); e.preventDefault(); }
});
let drag = null;
canvas.onmousedown = e => { drag = [e.clientX, e.clientY]; };
window.onmouseup = () => { drag = null; };
window.onmousemove = e => {
  if (!drag) return;
  azimuth += (e.clientX - drag[0]) * 0.01;
  elevation = Math.max(-0.2, Math.min(1.5, elevation + (e.clientY - drag[1]) * 0.01));
  drag = [e.clientX, e.clientY];
  draw();
};
canvas.onwheel = e => {
  distance = Math.max(300, Math.min(4000, distance * (e.deltaY > 0 ? 1.1 : 0.9)));
  e.preventDefault(); draw();
};
window.onresize = draw;
draw();
requestAnimationFrame(tick);
</script>
</body>
</html>
"###;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_carries_the_frames_and_escapes_the_name() {
        let replay = Replay {
            gait: "walker:<dir>".into(),
            wall_x_mm: 500,
            terrain: "flat".into(),
            ground: None,
            frames: vec![Frame {
                t: 0.02,
                segments: vec![[[0, 0, 0], [0, 0, 100]]],
                load_n: [26.0, 26.0],
            }],
            summary: "a </script> in a summary".into(),
        };
        let page = replay.to_html();
        assert!(page.contains("walker:&lt;dir&gt;"));
        assert!(page.contains(r#""segments":[[[0,0,0],[0,0,100]]]"#));
        assert_eq!(
            page.matches("</script>").count(),
            2,
            "the data cannot end a script"
        );
        assert!(!page.contains("{{"));
    }

    #[test]
    fn a_path_with_page_syntax_in_it_stays_a_path() {
        let replay = Replay {
            gait: "walker:runs/<!--x/{{DATA}}/{{TITLE}}".into(),
            wall_x_mm: 500,
            terrain: "flat".into(),
            ground: None,
            frames: Vec::new(),
            summary: "<!-- not a comment".into(),
        };
        let page = replay.to_html();
        // The data holds no `<`: no comment or end tag can open inside the script.
        let start = page.find(r#"type="application/json">"#).unwrap();
        let end = start + page[start..].find("</script>").unwrap();
        let data = &page[start + r#"type="application/json">"#.len()..end];
        assert!(!data.contains('<'), "{data}");
        let back: serde_json::Value = serde_json::from_str(data).unwrap();
        assert_eq!(back["gait"], "walker:runs/<!--x/{{DATA}}/{{TITLE}}");
        // The title is the escaped name, the data went in once.
        let title = &page[page.find("<title>").unwrap()..page.find("</title>").unwrap()];
        assert!(title.contains("&lt;!--x/{{DATA}}/{{TITLE}}"), "{title}");
        assert_eq!(page.matches(r#""wall_x_mm":500"#).count(), 1);
    }
}
