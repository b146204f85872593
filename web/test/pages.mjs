// Loads gaitlab pages in headless Chromium (Debian's /usr/bin/chromium, driven by
// playwright-core) and checks what a reader would see:
//
// - the page raises no console error and no uncaught exception;
// - the 3D view is drawn: its canvas is not one flat colour;
// - a replay shows every frame its file holds (the data element is counted here, not
//   taken from the page), and opens in under two seconds in software WebGL: the
//   fastest of up to three opens, since a virtual machine's stolen time only ever
//   adds to a wall time (docs/replay.md);
// - a 5 s replay (250 frames at 50 a second) is at most 1 MB;
// - a task's replay (one with a marker) draws the marker;
// - a report (a page without replay data) shows at least one figure.
//
// A screenshot of each page is saved beside it (NAME.png).
//
//   node web/test/pages.mjs PAGE.html...

import { readFileSync, statSync } from "node:fs";
import { chromium } from "playwright-core";

const MAX_5S_BYTES = 1 << 20;
const MAX_OPEN_MS = 2000;
const OPENS = 3;

function replayInFile(html) {
  const open = '<script id="replay" type="application/json">';
  const start = html.indexOf(open);
  if (start < 0) return null;
  const end = html.indexOf("</script>", start);
  return JSON.parse(html.slice(start + open.length, end));
}

const pages = process.argv.slice(2);
if (!pages.length) {
  console.error("usage: node web/test/pages.mjs PAGE.html...");
  process.exit(2);
}

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  args: [
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader", // WebGL in software: no GPU here
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
  ],
});
let failures = 0;
// Opens `path` in a new page whose errors go into `problems`; with `replay`, waits
// for the viewer and gives its status too.
async function open(path, replay, problems) {
  const page = await browser.newPage({ viewport: { width: 1100, height: 760 } });
  page.on("console", (m) => { if (m.type() === "error") problems.push("console error: " + m.text()); });
  page.on("pageerror", (e) => problems.push("uncaught: " + e.message));
  page.on("requestfailed", (r) => problems.push("request failed (the page must open offline): " + r.url()));
  await page.goto("file://" + path, { waitUntil: "load" });
  if (!replay) return { page, st: null };
  await page.waitForFunction(() => window.gaitlabReplay && (window.gaitlabReplay.ready || window.gaitlabReplay.error), null, { timeout: 10000 });
  return { page, st: await page.evaluate(() => ({ ...window.gaitlabReplay })) };
}

for (const path of pages) {
  const problems = [];
  const html = readFileSync(path, "utf8");
  const data = replayInFile(html);
  const written = data === null ? null : data.frames.length;
  let { page, st } = await open(path, written !== null, problems);
  const report = [];
  if (written !== null) {
    // Opened again while too slow, the fastest open kept: every other check is on
    // the page of that open, and every open's errors are reported.
    let opens = 1;
    while (!(st.openMs < MAX_OPEN_MS) && opens < OPENS && !st.error) {
      const again = await open(path, true, problems);
      opens++;
      if (again.st.openMs < st.openMs) {
        await page.close();
        ({ page, st } = again);
      } else {
        await again.page.close();
      }
    }
    if (st.error) problems.push("viewer error: " + st.error);
    if (st.frames !== written) problems.push(`the page holds ${st.frames} frames, the file ${written}`);
    if (st.marker !== Boolean(data.marker)) problems.push(`the file's marker ${JSON.stringify(data.marker)}, the page drew it: ${st.marker}`);
    const shown = await page.evaluate(() => window.gaitlabReplay.showAll());
    if (shown !== written) problems.push(`${shown} frames shown of ${written} written`);
    if (!(st.openMs < MAX_OPEN_MS)) problems.push(`opened in ${st.openMs} ms at the fastest of ${opens} (at most ${MAX_OPEN_MS})`);
    const bytes = statSync(path).size;
    // A replay of 5 s at 50 frames a second: 251 frames, the start's and one every 20 ms.
    if (written <= 251 && written >= 250 && bytes > MAX_5S_BYTES) {
      problems.push(`a 5 s replay of ${bytes} bytes (at most ${MAX_5S_BYTES})`);
    }
    report.push(`${written} frames`, `${(bytes / 1024).toFixed(0)} KiB`, `opened in ${st.openMs.toFixed(0)} ms` + (opens > 1 ? ` (the fastest of ${opens})` : ""));
    // The picture shows the middle of the trial.
    await page.evaluate((k) => {
      const slider = document.getElementById("time");
      slider.value = k;
      slider.dispatchEvent(new Event("input"));
    }, Math.floor(written / 2));
  }
  if (written === null) {
    // A report: its figures are inline SVG, drawn on the page.
    const figures = await page.evaluate(() => document.querySelectorAll("figure svg").length);
    if (figures < 1) problems.push("a report with no figure");
    report.push(`${figures} figures`);
  }
  // Every canvas that draws the view (WebGL) must hold more than one colour.
  const blank = await page.evaluate(() => {
    const out = [];
    for (const c of document.querySelectorAll("canvas")) {
      const probe = document.createElement("canvas");
      probe.width = 64; probe.height = 64;
      const ctx = probe.getContext("2d");
      ctx.drawImage(c, 0, 0, 64, 64);
      const d = ctx.getImageData(0, 0, 64, 64).data, colours = new Set();
      for (let i = 0; i < d.length; i += 4) colours.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
      if (colours.size < 8) out.push((c.id || "the 3D view") + " (" + colours.size + " colours)");
    }
    return out;
  });
  for (const b of blank) problems.push("blank canvas: " + b);
  const shot = path.replace(/\.html$/, ".png");
  await page.screenshot({ path: shot });
  await page.close();
  if (problems.length) {
    failures++;
    console.log(`FAIL ${path}\n  ` + problems.join("\n  "));
  } else {
    console.log(`ok   ${path}: ${report.join(", ")}; screenshot ${shot}`);
  }
}
await browser.close();
if (failures) {
  console.log(`${failures} of ${pages.length} pages failed`);
  process.exit(1);
}
console.log(`${pages.length} pages passed`);
