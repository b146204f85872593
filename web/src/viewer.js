// gaitlab's replay viewer: draws a recorded trial (the JSON in the page's
// `#replay` element, written by crates/gait-runs/src/replay.rs) with three.js.
//
// The robot is its own MJCF geoms, posed frame by frame; under each foot its four
// force sensors (bars as tall as their load), its ZMP from them (a dot) and the
// support polygon (the outline of the loaded soles); the pose target when the gait
// holds a pose; the ground (flat, or the terrain's heights), the start line, the
// sonars' wall and the path of the centre of mass; a level-3 task's marker and the
// heading to face there. Three plots under the view (distance, torso tilt, yaw), the
// soles and the path from above follow the time slider and seek on a click.
//
// `window.gaitlabReplay` tells a test what the page holds and shows.

import {
  AmbientLight,
  BoxGeometry,
  BufferGeometry,
  CapsuleGeometry,
  Color,
  CylinderGeometry,
  DirectionalLight,
  DoubleSide,
  Float32BufferAttribute,
  Group,
  HemisphereLight,
  Line,
  LineBasicMaterial,
  LineLoop,
  LineSegments,
  Mesh,
  MeshStandardMaterial,
  PCFSoftShadowMap,
  PerspectiveCamera,
  PlaneGeometry,
  Quaternion,
  Scene,
  SphereGeometry,
  Vector3,
  WebGLRenderer,
} from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";

const startedAt = performance.now();
const replay = JSON.parse(document.getElementById("replay").textContent);
const frames = replay.frames;
const status = {
  frames: frames.length,
  shown: 0,
  index: 0,
  ready: false,
  openMs: null,
  viewerMs: null,
  error: null,
  marker: false,
};
window.gaitlabReplay = status;

const MM = 0.001;
const FOOT_COLOURS = [0x2a6fdb, 0xd9482b]; // left blue, right red
const view = document.getElementById("view");
const slider = document.getElementById("time");
const clock = document.getElementById("clock");
const readout = document.getElementById("readout");
const playButton = document.getElementById("play");
const follow = document.getElementById("follow");

document.getElementById("info").textContent =
  replay.gait + " on " + replay.terrain + " - " + replay.summary +
  " - drag to turn, right-drag to pan, wheel to zoom, space to pause";
document.getElementById("legend").innerHTML =
  '<span style="background:#2a6fdb"></span>left foot' +
  '<span style="background:#d9482b"></span>right foot' +
  '<span style="background:#333"></span>support polygon' +
  " (bars: force sensors, 2 mm a newton; dots: each foot's ZMP)" +
  (replay.target ? '<span style="background:#f2b705"></span>target of pose ' + replay.target.id : "") +
  (replay.marker ? '<span style="background:#e0218a"></span>marker and heading to face' : "") +
  '<span style="background:#7a4fb8"></span>path';

// --- the scene, z up, metres ------------------------------------------------
const renderer = new WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
renderer.shadowMap.enabled = true;
renderer.shadowMap.type = PCFSoftShadowMap;
view.appendChild(renderer.domElement);

const scene = new Scene();
scene.background = new Color(0xeef0f2);
const camera = new PerspectiveCamera(40, 1, 0.01, 50);
camera.up.set(0, 0, 1);
// Looking at the robot from its front left, about 1.4 m away.
camera.position.set(-0.75, -1.1, 0.5);
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.set(0, 0, 0.2);
controls.enableDamping = false;
controls.addEventListener("change", () => render());

scene.add(new HemisphereLight(0xffffff, 0x8a8f80, 1.6));
scene.add(new AmbientLight(0xffffff, 0.25));
const sun = new DirectionalLight(0xffffff, 2.2);
sun.position.set(-1.0, -1.5, 3.0);
sun.castShadow = true;
sun.shadow.mapSize.set(1024, 1024);
const shadowBox = sun.shadow.camera;
shadowBox.left = -0.8; shadowBox.right = 0.8; shadowBox.top = 0.8; shadowBox.bottom = -0.8;
shadowBox.near = 0.5; shadowBox.far = 8;
scene.add(sun);
scene.add(sun.target);

// The terrain's height under (x, y), millimetres: bilinear between grid points.
const ground = replay.ground || null;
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

// --- the ground --------------------------------------------------------------
const groundMaterial = new MeshStandardMaterial({ color: 0xc9cfc4, roughness: 0.95, side: DoubleSide });
const lastX = frames.length ? frames[frames.length - 1].body[0] : 0;
const x0 = ground ? ground.x0_mm : -400;
const x1 = Math.max(replay.wall_x_mm + 300, lastX + 500);
if (ground) {
  // The terrain's own grid, one vertex per height sample.
  const g = ground, pos = [], idx = [];
  for (let r = 0; r < g.rows; r++) {
    for (let c = 0; c < g.cols; c++) {
      pos.push((g.x0_mm + c * g.dx_mm) * MM, (g.y0_mm + r * g.dy_mm) * MM, g.z_mm[r * g.cols + c] * MM);
    }
  }
  for (let r = 0; r + 1 < g.rows; r++) {
    for (let c = 0; c + 1 < g.cols; c++) {
      const a = r * g.cols + c, b = a + 1, d = a + g.cols, e = d + 1;
      idx.push(a, b, e, a, e, d);
    }
  }
  const geo = new BufferGeometry();
  geo.setAttribute("position", new Float32BufferAttribute(pos, 3));
  geo.setIndex(idx);
  geo.computeVertexNormals();
  const mesh = new Mesh(geo, groundMaterial);
  mesh.receiveShadow = true;
  scene.add(mesh);
} else {
  const plane = new Mesh(new PlaneGeometry((x1 - x0) * MM, 0.8), groundMaterial);
  plane.position.set((x0 + x1) / 2 * MM, 0, 0);
  plane.receiveShadow = true;
  scene.add(plane);
}
// Grid lines every 5 cm (every 50 cm darker), following the terrain.
{
  const light = [], dark = [];
  const segment = (list, ax, ay, bx, by) => {
    const n = ground ? Math.max(1, Math.ceil(Math.hypot(bx - ax, by - ay) / 25)) : 1;
    for (let k = 0; k < n; k++) {
      const px = ax + (bx - ax) * k / n, py = ay + (by - ay) * k / n;
      const qx = ax + (bx - ax) * (k + 1) / n, qy = ay + (by - ay) * (k + 1) / n;
      list.push(px * MM, py * MM, (hz(px, py) + 0.5) * MM, qx * MM, qy * MM, (hz(qx, qy) + 0.5) * MM);
    }
  };
  const gx0 = Math.ceil(x0 / 50) * 50;
  for (let x = gx0; x <= x1; x += 50) segment(x % 500 === 0 ? dark : light, x, -400, x, 400);
  for (let y = -400; y <= 400; y += 50) segment(y % 500 === 0 ? dark : light, x0, y, x1, y);
  const lines = (list, colour) => {
    const geo = new BufferGeometry();
    geo.setAttribute("position", new Float32BufferAttribute(list, 3));
    scene.add(new LineSegments(geo, new LineBasicMaterial({ color: colour })));
  };
  lines(light, 0xb3b9ae);
  lines(dark, 0x8d9488);
  const start = [];
  segment(start, 0, -400, 0, 400);
  lines(start, 0x3d8f3d);
}
// The sonars' wall: its face at wall_x_mm, 2 cm thick, standing on the ground.
{
  const wz = hz(replay.wall_x_mm, 0);
  const wall = new Mesh(
    new BoxGeometry(0.02, 0.8, 0.6),
    new MeshStandardMaterial({ color: 0xb39b82, roughness: 0.8, transparent: true, opacity: 0.85 }),
  );
  wall.position.set((replay.wall_x_mm + 10) * MM, 0, (wz + 300) * MM);
  wall.castShadow = true;
  wall.receiveShadow = true;
  scene.add(wall);
}

// --- the robot ---------------------------------------------------------------
function shapeGeometry(s) {
  const [a, b, c] = s.size.map((v) => v * 1e-4);
  switch (s.kind) {
    case "box": return new BoxGeometry(2 * a, 2 * b, 2 * c);
    case "sphere": return new SphereGeometry(a, 24, 16);
    case "ellipsoid": return new SphereGeometry(1, 24, 16).scale(a, b, c);
    // MuJoCo's capsules and cylinders lie along their z axis, three.js's along y.
    case "capsule": return new CapsuleGeometry(a, 2 * b, 6, 16).rotateX(Math.PI / 2);
    case "cylinder": return new CylinderGeometry(a, a, 2 * b, 20).rotateX(Math.PI / 2);
    // A mesh's vertices are not in the replay: its bounding box stands in.
    default: return new BoxGeometry(2 * a || 0.01, 2 * b || 0.01, 2 * c || 0.01);
  }
}
const geomMeshes = replay.shapes.map((s) => {
  const [r, g, b, a] = s.rgba;
  const material = new MeshStandardMaterial({
    color: new Color(r, g, b),
    roughness: 0.55,
    metalness: 0.05,
    transparent: a < 1,
    opacity: a,
  });
  const mesh = new Mesh(shapeGeometry(s), material);
  mesh.castShadow = true;
  mesh.receiveShadow = true;
  scene.add(mesh);
  return mesh;
});

function setPose(object, ints, k) {
  object.position.set(ints[k] * MM, ints[k + 1] * MM, ints[k + 2] * MM);
  object.quaternion.set(ints[k + 4], ints[k + 5], ints[k + 6], ints[k + 3]).normalize();
}

// Each foot: a frame the sensors, the ZMP and the target ride on.
const feet = replay.feet.map((info, k) => {
  const frame = new Group();
  scene.add(frame);
  const colour = FOOT_COLOURS[k];
  // The sensors' bars, the ZMP and a pose's target are drawn on the sole's top face:
  // under it they would hide in the ground.
  const top = info.sole_z_mm * MM + 2 * replay.shapes[info.sole].size[2] * 1e-4;
  const z = top + 0.0008;
  const bars = info.fsr_mm.map(([x, y]) => {
    const bar = new Mesh(
      new BoxGeometry(0.008, 0.008, 1).translate(0, 0, 0.5),
      new MeshStandardMaterial({ color: colour, roughness: 0.4, transparent: true, opacity: 0.9 }),
    );
    bar.position.set(x * MM, y * MM, top);
    frame.add(bar);
    return bar;
  });
  const zmp = new Mesh(
    new SphereGeometry(0.006, 16, 12),
    new MeshStandardMaterial({ color: colour, emissive: colour, emissiveIntensity: 0.6 }),
  );
  zmp.position.z = z;
  frame.add(zmp);
  return { frame, bars, zmp, z };
});
if (replay.target) {
  const t = replay.target;
  const z = feet[t.foot].z - 0.0003;
  const pts = [
    [t.x_mm[0], t.y_mm[0]], [t.x_mm[1], t.y_mm[0]], [t.x_mm[1], t.y_mm[1]], [t.x_mm[0], t.y_mm[1]],
  ].flatMap(([x, y]) => [x * MM, y * MM, z]);
  const geo = new BufferGeometry();
  geo.setAttribute("position", new Float32BufferAttribute(pts, 3));
  feet[t.foot].frame.add(new LineLoop(geo, new LineBasicMaterial({ color: 0xf2b705 })));
  const fill = new Mesh(
    new PlaneGeometry((t.x_mm[1] - t.x_mm[0]) * MM, (t.y_mm[1] - t.y_mm[0]) * MM),
    new MeshStandardMaterial({ color: 0xf2b705, transparent: true, opacity: 0.6, side: DoubleSide }),
  );
  fill.position.set((t.x_mm[0] + t.x_mm[1]) / 2 * MM, (t.y_mm[0] + t.y_mm[1]) / 2 * MM, z);
  feet[t.foot].frame.add(fill);
}

// The support polygon: the convex hull of the bottom corners of the loaded soles.
const LOADED_N = 1.0;
const support = new LineLoop(new BufferGeometry(), new LineBasicMaterial({ color: 0x333333 }));
scene.add(support);
function hull(points) {
  const p = points.slice().sort((a, b) => a[0] - b[0] || a[1] - b[1]);
  if (p.length < 3) return p;
  const cross = (o, a, b) => (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  const lower = [], upper = [];
  for (const q of p) {
    while (lower.length >= 2 && cross(lower[lower.length - 2], lower[lower.length - 1], q) <= 0) lower.pop();
    lower.push(q);
  }
  for (const q of p.slice().reverse()) {
    while (upper.length >= 2 && cross(upper[upper.length - 2], upper[upper.length - 1], q) <= 0) upper.pop();
    upper.push(q);
  }
  return lower.slice(0, -1).concat(upper.slice(0, -1));
}
const corner = new Vector3(), soleQuat = new Quaternion();
// A foot's sole boxes: the first (`sole`) and any more (`more`), each with its
// shape and its centre in the foot's frame, millimetres.
function soleBoxes(info) {
  return [{ shape: info.sole, xy_mm: info.sole_xy_mm }].concat(info.more || []);
}
function supportPolygon(f) {
  const points = [];
  replay.feet.forEach((info, k) => {
    if (f.load_n[k] < LOADED_N) return;
    // Every box of the sole (a sole may be the union of several).
    for (const shape of soleBoxes(info).map((b) => b.shape)) {
      const s = replay.shapes[shape], g = f.geoms, b = 7 * shape;
      const [hx, hy, hzs] = s.size.map((v) => v * 1e-4);
      soleQuat.set(g[b + 4], g[b + 5], g[b + 6], g[b + 3]).normalize();
      for (const [sx, sy] of [[1, 1], [1, -1], [-1, -1], [-1, 1]]) {
        corner.set(sx * hx, sy * hy, -hzs).applyQuaternion(soleQuat);
        points.push([corner.x + g[b] * MM, corner.y + g[b + 1] * MM]);
      }
    }
  });
  const h = hull(points);
  const flat = h.flatMap(([x, y]) => [x, y, (hz(x / MM, y / MM) + 1.5) * MM]);
  support.geometry.dispose();
  support.geometry = new BufferGeometry();
  support.geometry.setAttribute("position", new Float32BufferAttribute(flat, 3));
}

// The path of the centre of mass on the ground.
const pathPoints = frames.flatMap((f) => [f.body[0] * MM, f.body[1] * MM, (hz(f.body[0], f.body[1]) + 2) * MM]);
const pathGeometry = new BufferGeometry();
pathGeometry.setAttribute("position", new Float32BufferAttribute(pathPoints, 3));
scene.add(new Line(pathGeometry, new LineBasicMaterial({ color: 0x7a4fb8 })));

// A level-3 task's marker: a disc on the floor as wide as the reach it asks for,
// with an arrow along the heading to face there.
const MARKER_COLOUR = 0xe0218a;
if (replay.marker) {
  const m = replay.marker;
  const [mx, my] = m.xy_mm;
  const disc = new Mesh(
    new CylinderGeometry(0.1, 0.1, 0.002, 40),
    new MeshStandardMaterial({ color: MARKER_COLOUR, transparent: true, opacity: 0.55 }),
  );
  disc.rotation.x = Math.PI / 2;
  disc.position.set(mx * MM, my * MM, (hz(mx, my) + 1) * MM);
  scene.add(disc);
  const a = (m.heading_deg * Math.PI) / 180;
  const arrow = new BufferGeometry();
  const z = (hz(mx, my) + 3) * MM, L = 0.18;
  const tip = [mx * MM + L * Math.cos(a), my * MM + L * Math.sin(a)];
  const side = (s) => [tip[0] - 0.05 * Math.cos(a + s), tip[1] - 0.05 * Math.sin(a + s)];
  arrow.setAttribute("position", new Float32BufferAttribute([
    mx * MM, my * MM, z, ...tip, z,
    ...tip, z, ...side(0.5), z,
    ...tip, z, ...side(-0.5), z,
  ], 3));
  scene.add(new LineSegments(arrow, new LineBasicMaterial({ color: MARKER_COLOUR })));
  status.marker = true;
}

// --- plots -------------------------------------------------------------------
const series = [
  { id: "plot-distance", label: "distance (m)", value: (f) => f.body[0] * MM, colour: "#7a4fb8" },
  { id: "plot-tilt", label: "torso tilt (deg)", value: (f) => f.body[2] / 10, colour: "#d9482b" },
  { id: "plot-yaw", label: "yaw (deg)", value: (f) => f.body[3] / 10, colour: "#2a6fdb" },
];
const endT = frames.length ? frames[frames.length - 1].t : 0;
for (const s of series) {
  s.canvas = document.getElementById(s.id);
  s.values = frames.map(s.value);
  let lo = Math.min(0, ...s.values), hi = Math.max(0, ...s.values);
  if (hi - lo < 1e-6) hi = lo + 1;
  const pad = 0.08 * (hi - lo);
  s.lo = lo - pad; s.hi = hi + pad;
  s.canvas.onclick = (e) => {
    const r = s.canvas.getBoundingClientRect();
    const t = (e.clientX - r.left - 40) / Math.max(1, r.width - 48) * endT;
    let k = 0;
    while (k < frames.length - 1 && frames[k + 1].t <= t) k++;
    seek(k);
  };
}
// A panel under the view, cleared at the screen's pixel density: its context, drawn
// in CSS pixels, and its width and height.
function panel(c) {
  const dpr = window.devicePixelRatio;
  const w = c.width = Math.max(1, c.clientWidth * dpr), h = c.height = Math.max(1, c.clientHeight * dpr);
  const ctx = c.getContext("2d");
  ctx.clearRect(0, 0, w, h);
  ctx.scale(dpr, dpr);
  return [ctx, w / dpr, h / dpr];
}

function drawPlot(s) {
  const [ctx, W, H] = panel(s.canvas);
  const L = 40, R = 8, T = 16, B = 16;
  const X = (t) => L + (W - L - R) * (endT > 0 ? t / endT : 0);
  const Y = (v) => T + (H - T - B) * (1 - (v - s.lo) / (s.hi - s.lo));
  ctx.font = "11px system-ui, sans-serif";
  ctx.fillStyle = "#444";
  ctx.fillText(s.label, L, 11);
  ctx.strokeStyle = "#ccc";
  ctx.beginPath(); ctx.moveTo(L, Y(0)); ctx.lineTo(W - R, Y(0)); ctx.stroke();
  ctx.fillText(s.hi.toFixed(2), 2, T + 4);
  ctx.fillText(s.lo.toFixed(2), 2, H - B);
  ctx.fillText(endT.toFixed(1) + " s", W - R - 30, H - 3);
  ctx.strokeStyle = s.colour; ctx.lineWidth = 1.5;
  ctx.beginPath();
  frames.forEach((f, k) => (k ? ctx.lineTo(X(f.t), Y(s.values[k])) : ctx.moveTo(X(f.t), Y(s.values[k]))));
  ctx.stroke();
  if (frames.length) {
    const f = frames[status.index];
    ctx.strokeStyle = "#222"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(X(f.t), T); ctx.lineTo(X(f.t), H - B); ctx.stroke();
    ctx.fillStyle = "#222";
    ctx.fillText(s.values[status.index].toFixed(2), Math.min(X(f.t) + 4, W - 40), T + 10);
  }
}

// The soles from above, each in its foot's frame (forward up, the robot's left to
// the left): the sole, its four sensors as discs as large as their load, the ZMP
// and a pose's target region, as the paper's figures 5 and 6 draw them.
const solesCanvas = document.getElementById("plot-soles");
function drawSoles(f) {
  const [ctx, W, H] = panel(solesCanvas);
  ctx.font = "11px system-ui, sans-serif";
  ctx.fillStyle = "#444";
  ctx.fillText("soles from above: sensors, ZMP" + (replay.target ? ", target" : ""), 6, 11);
  // Each sole's boxes as [x, y, half length, half width], millimetres.
  const boxes = replay.feet.map((info) =>
    soleBoxes(info).map((b) => {
      const size = replay.shapes[b.shape].size.map((v) => v * 1e-1);
      return [b.xy_mm[0], b.xy_mm[1], size[0], size[1]];
    }));
  const extent = (k, i) => Math.max(...boxes[k].map((b) => Math.abs(b[i] - boxes[k][0][i]) + b[2 + i]));
  const long = Math.max(2 * extent(0, 0), 2 * extent(1, 0)), wide = Math.max(2 * extent(0, 1), 2 * extent(1, 1));
  const scale = Math.min((H - 34) / long, (W / 2 - 16) / wide); // pixels a millimetre
  replay.feet.forEach((info, k) => {
    // Left foot in the left half: its centre, x forward is up the canvas.
    const cx = W * (k === 0 ? 0.27 : 0.73), cy = 16 + (H - 34) / 2;
    const P = (x, y) => [cx - (y - info.sole_xy_mm[1]) * scale, cy - (x - info.sole_xy_mm[0]) * scale];
    ctx.fillStyle = f.load_n[k] >= LOADED_N ? "#e6e6ea" : "#f7f7f7";
    ctx.strokeStyle = "#555";
    for (const [bx, by, hx, hy] of boxes[k]) ctx.fillRect(...P(bx + hx, by + hy), 2 * hy * scale, 2 * hx * scale);
    for (const [bx, by, hx, hy] of boxes[k]) ctx.strokeRect(...P(bx + hx, by + hy), 2 * hy * scale, 2 * hx * scale);
    const t = replay.target;
    if (t && t.foot === k) {
      // The regions are 5 mm wide: drawn at least 6 pixels so they can be seen.
      const [tx, ty] = P((t.x_mm[0] + t.x_mm[1]) / 2, (t.y_mm[0] + t.y_mm[1]) / 2);
      const tw = Math.max(6, (t.y_mm[1] - t.y_mm[0]) * scale), th = Math.max(6, (t.x_mm[1] - t.x_mm[0]) * scale);
      ctx.fillStyle = "rgba(242,183,5,0.6)";
      ctx.strokeStyle = "#b88700";
      ctx.lineWidth = 1.5;
      ctx.fillRect(tx - tw / 2, ty - th / 2, tw, th);
      ctx.strokeRect(tx - tw / 2, ty - th / 2, tw, th);
      ctx.lineWidth = 1;
    }
    const colour = "#" + FOOT_COLOURS[k].toString(16).padStart(6, "0");
    info.fsr_mm.forEach(([x, y], j) => {
      const n = f.fsr[k][j] / 10, [px, py] = P(x, y);
      ctx.strokeStyle = colour;
      ctx.beginPath(); ctx.arc(px, py, 2.5, 0, 2 * Math.PI); ctx.stroke();
      if (n > 0.05) {
        ctx.fillStyle = colour + "66";
        ctx.beginPath(); ctx.arc(px, py, 2.5 + 2.2 * Math.sqrt(n), 0, 2 * Math.PI); ctx.fill();
      }
    });
    const z = f.zmp[k];
    if (z) {
      const [px, py] = P(z[0] / 10, z[1] / 10);
      ctx.fillStyle = "#111";
      ctx.strokeStyle = "#fff";
      ctx.beginPath(); ctx.arc(px, py, 2.5, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    }
    ctx.fillStyle = "#444";
    ctx.fillText((k === 0 ? "L " : "R ") + f.load_n[k].toFixed(1) + " N", cx - 20, H - 3);
  });
}

// The path from above (x forward up the canvas, y left to the left): where the
// trial started, the path of the centre of mass so far, the body's heading now and a
// task's marker with the heading to face there.
const aboveCanvas = document.getElementById("plot-above");
function drawAbove(k) {
  if (!aboveCanvas) return;
  const [ctx, W, H] = panel(aboveCanvas);
  ctx.font = "11px system-ui, sans-serif";
  ctx.fillStyle = "#444";
  ctx.fillText("from above: path" + (replay.marker ? ", marker" : ""), 6, 11);
  const xs = frames.map((f) => f.body[0]), ys = frames.map((f) => f.body[1]);
  if (replay.marker) { xs.push(replay.marker.xy_mm[0]); ys.push(replay.marker.xy_mm[1]); }
  const pad = 150; // millimetres around what is drawn
  const x0 = Math.min(...xs) - pad, x1 = Math.max(...xs) + pad;
  const y0 = Math.min(...ys) - pad, y1 = Math.max(...ys) + pad;
  const scale = Math.min((H - 20) / (x1 - x0), (W - 8) / (y1 - y0)); // pixels a millimetre
  const cx = W / 2, cy = 14 + (H - 20) / 2, mx = (x0 + x1) / 2, my = (y0 + y1) / 2;
  const P = (x, y) => [cx - (y - my) * scale, cy - (x - mx) * scale];
  const arrowAt = (x, y, deg, len, colour) => {
    const a = (deg * Math.PI) / 180, [px, py] = P(x, y);
    const [qx, qy] = P(x + len * Math.cos(a), y + len * Math.sin(a));
    ctx.strokeStyle = colour;
    ctx.beginPath(); ctx.moveTo(px, py); ctx.lineTo(qx, qy); ctx.stroke();
    ctx.beginPath(); ctx.arc(qx, qy, 2, 0, 2 * Math.PI); ctx.stroke();
  };
  if (replay.marker) {
    const m = replay.marker, [px, py] = P(m.xy_mm[0], m.xy_mm[1]);
    ctx.fillStyle = "rgba(224,33,138,0.35)";
    ctx.beginPath(); ctx.arc(px, py, Math.max(3, 100 * scale), 0, 2 * Math.PI); ctx.fill();
    arrowAt(m.xy_mm[0], m.xy_mm[1], m.heading_deg, 120, "#e0218a");
  }
  if (!frames.length) return;
  ctx.strokeStyle = "#7a4fb8";
  ctx.beginPath();
  frames.slice(0, k + 1).forEach((f, i) => {
    const [px, py] = P(f.body[0], f.body[1]);
    if (i === 0) ctx.moveTo(px, py); else ctx.lineTo(px, py);
  });
  ctx.stroke();
  const [sx, sy] = P(frames[0].body[0], frames[0].body[1]);
  ctx.fillStyle = "#444";
  ctx.fillRect(sx - 2, sy - 2, 4, 4);
  const f = frames[k];
  arrowAt(f.body[0], f.body[1], f.body[3] / 10, 100, "#222");
}

// --- showing a frame ---------------------------------------------------------
const seen = new Uint8Array(frames.length);
const followOffset = new Vector3();
function show(k) {
  status.index = k;
  const f = frames[k];
  if (!f) return;
  if (!seen[k]) { seen[k] = 1; status.shown++; }
  geomMeshes.forEach((m, g) => setPose(m, f.geoms, 7 * g));
  feet.forEach((foot, s) => {
    setPose(foot.frame, f.feet[s], 0);
    foot.bars.forEach((bar, j) => {
      const n = f.fsr[s][j] / 10;
      bar.visible = n > 0.05;
      bar.scale.set(1, 1, Math.max(1e-4, n * 0.002)); // 2 mm a newton
    });
    const z = f.zmp[s];
    foot.zmp.visible = z !== null;
    if (z) foot.zmp.position.set(z[0] * 1e-4, z[1] * 1e-4, foot.z);
  });
  supportPolygon(f);
  pathGeometry.setDrawRange(0, k + 1);
  if (follow.checked) {
    const to = new Vector3(f.body[0] * MM, f.body[1] * MM, (hz(f.body[0], f.body[1]) + 280) * MM);
    followOffset.subVectors(to, controls.target);
    controls.target.add(followOffset);
    camera.position.add(followOffset);
    sun.position.add(followOffset);
    sun.target.position.copy(controls.target);
  }
  slider.value = k;
  clock.textContent = f.t.toFixed(2) + " s";
  readout.textContent =
    "t " + f.t.toFixed(2) + " s   distance " + (f.body[0] * MM).toFixed(3) + " m\n" +
    "tilt " + (f.body[2] / 10).toFixed(1) + " deg   yaw " + (f.body[3] / 10).toFixed(1) + " deg\n" +
    "load L " + f.load_n[0].toFixed(1) + " N   R " + f.load_n[1].toFixed(1) + " N";
  for (const s of series) drawPlot(s);
  drawSoles(f);
  drawAbove(k);
  render();
}
function render() {
  renderer.render(scene, camera);
}
function resize() {
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h);
  camera.aspect = w / Math.max(1, h);
  camera.updateProjectionMatrix();
  show(status.index);
}

// --- time --------------------------------------------------------------------
let playing = true, last = null, speed = 1, clockT = 0;
slider.max = Math.max(frames.length - 1, 0);
function setPlaying(on) { playing = on; playButton.textContent = on ? "pause" : "play"; }
function seek(k) { clockT = frames[k].t; setPlaying(false); show(k); }
function tick(now) {
  if (playing && frames.length > 1) {
    if (last !== null) {
      // A clock of its own: frame times are only where the clock is read.
      clockT += speed * (now - last) / 1000;
      let k = status.index;
      if (clockT > endT + 0.5) { clockT = 0; k = 0; } // hold the last frame 0.5 s
      while (k < frames.length - 1 && frames[k + 1].t <= clockT) k++;
      if (k !== status.index) show(k);
    }
    last = now;
  } else {
    last = null;
  }
  requestAnimationFrame(tick);
}
playButton.onclick = () => { setPlaying(!playing); playButton.blur(); };
slider.oninput = () => seek(+slider.value);
document.getElementById("speed").onchange = (e) => { speed = +e.target.value; };
follow.onchange = () => show(status.index);
document.addEventListener("keydown", (e) => {
  if (e.key === " ") { setPlaying(!playing); e.preventDefault(); }
});
window.addEventListener("resize", resize);

// For tests: pause, and show every frame in turn (each one drawn).
status.showAll = () => {
  setPlaying(false);
  for (let k = 0; k < frames.length; k++) show(k);
  return status.shown;
};

try {
  resize();
  status.ready = true;
  // From the navigation's start: reading the page, the viewer and the first frame.
  status.openMs = performance.now();
  status.viewerMs = performance.now() - startedAt;
  requestAnimationFrame(tick);
} catch (e) {
  status.error = String(e);
  throw e;
}
