// Browser test of sinew's 3-D view (crates/sinew-report/assets/viewer.js) in headless Chromium,
// on the pages tests/browser/run.sh writes into OUT (argument 1):
//   OUT/seed000/report.html   the seed-000 study report (21 x 21 grid, 401 frames) with the viewer
//   OUT/seed000_view.html     `sinew view --study-output` of the same folder
//   OUT/arm26_meshes.html     `sinew view` of arm26 over its IK motion with the generated meshes
//   OUT/arm26_bones.html      the same without meshes (bones only)
// Checks: no console errors; the canvas draws non-background pixels; two frames differ; the
// device path's drawn endpoints coincide with the engine's attachment points (the header's
// full-precision points, projected with the page's camera onto cyan attachment pixels, and equal
// to the JS-side path data to float32 precision); the report is under 10 MB and opens (viewer
// ready) in under 2 s; meshes render. Screenshots go to OUT/screenshots/. Exit code 1 on failure.
"use strict";
const { chromium } = require("playwright-core");
const fs = require("fs");
const os = require("os");
const path = require("path");

const OUT = path.resolve(process.argv[2] || "target/browser-view");
const SHOTS = path.join(OUT, "screenshots");
fs.mkdirSync(SHOTS, { recursive: true });
const failures = [];
function check(ok, what) {
  console.log((ok ? "ok   " : "FAIL ") + what);
  if (!ok) failures.push(what);
}

const ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
  "--disable-sync", "--no-first-run", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"];

// Canvas pixels (RGBA, top row first) through a 2-D canvas copy.
async function canvasPixels(page, index) {
  return page.evaluate((i) => {
    const v = window.sinewViewers[i], c = v.canvas;
    v.draw();
    const t = document.createElement("canvas");
    t.width = c.width; t.height = c.height;
    const g = t.getContext("2d");
    g.drawImage(c, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    return { w: c.width, h: c.height, dpr: c.width / c.getBoundingClientRect().width, data: Array.from(d) };
  }, index);
}

function nonBackground(px) {
  const bg = [246, 247, 249];
  let n = 0;
  for (let i = 0; i < px.data.length; i += 4) {
    if (Math.abs(px.data[i] - bg[0]) > 6 || Math.abs(px.data[i + 1] - bg[1]) > 6 || Math.abs(px.data[i + 2] - bg[2]) > 6) n++;
  }
  return n;
}

function differing(a, b) {
  let n = 0;
  for (let i = 0; i < a.data.length; i += 4) {
    if (a.data[i] !== b.data[i] || a.data[i + 1] !== b.data[i + 1] || a.data[i + 2] !== b.data[i + 2]) n++;
  }
  return n;
}

// Pixels of the mesh colour (warm off-white, flat shaded): r > g > b, g - b >= half of r - b.
function meshPixels(px) {
  let n = 0;
  for (let i = 0; i < px.data.length; i += 4) {
    const r = px.data[i], g = px.data[i + 1], b = px.data[i + 2];
    if (r > 70 && r - b > 14 && g - b > 0.5 * (r - b) && r >= g) n++;
  }
  return n;
}

async function open(ctx, file, errors) {
  const page = await ctx.newPage();
  page.on("console", (m) => { if (m.type() === "error") errors.push(file + ": console: " + m.text()); });
  page.on("pageerror", (e) => errors.push(file + ": uncaught: " + e.message));
  page.on("requestfailed", (r) => errors.push(file + ": request failed: " + r.url()));
  const t0 = Date.now();
  await page.goto("file://" + path.join(OUT, file), { waitUntil: "load" });
  await page.waitForFunction(() => window.sinewViewerReady === true, null, { timeout: 20000 });
  const wall = Date.now() - t0;
  const inPage = await page.evaluate(() => {
    const n = performance.getEntriesByType("navigation")[0], t = window.sinewViewerTiming;
    return { dcl: n.domContentLoadedEventEnd, load: n.loadEventEnd, start: t.start_ms, ready: t.ready_ms };
  });
  return { page, wall, inPage };
}

(async () => {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), "sinew-chromium-"));
  const ctx = await chromium.launchPersistentContext(profile, { executablePath: "/usr/bin/chromium", headless: true, args: ARGS, viewport: { width: 1200, height: 900 } });
  const errors = [];
  try {
    // ---- the seed-000 report ----
    const report = path.join(OUT, "seed000", "report.html");
    const mb = fs.statSync(report).size / 1e6;
    check(mb < 10, `seed-000 report.html size ${mb.toFixed(2)} MB < 10 MB`);
    // Opening time: three opens in the running browser (the machine may be shared: the median counts).
    const walls = [];
    for (let k = 0; k < 3; k++) {
      const o = await open(ctx, "seed000/report.html", errors);
      walls.push(o.wall);
      console.log(`     open ${k + 1}: ${o.wall} ms (in page: DOM ready ${o.inPage.dcl.toFixed(0)} ms, viewer start ${o.inPage.start.toFixed(0)} ms, drawn ${o.inPage.ready.toFixed(0)} ms, load ${o.inPage.load.toFixed(0)} ms)`);
      await o.page.close();
    }
    const median = walls.slice().sort((a, b) => a - b)[1];
    check(median < 2000, `seed-000 report opens (load, viewer drawn) in a median ${median} ms < 2000 ms (${walls.join(", ")} ms)`);
    const { page } = await open(ctx, "seed000/report.html", errors);
    const info = await page.evaluate(() => {
      const v = window.sinewViewer;
      return { gl: !!v.gl, frames: v.nf, scenes: v.header.scenes.map((s) => s.name), devices: v.header.scenes.map((s) => s.devices.length) };
    });
    check(info.gl, "WebGL context created");
    check(info.frames === 401, `viewer has ${info.frames} frames (401 expected for the flexion motion)`);
    check(info.scenes.length === 2 && info.devices[1] === 1, `scenes ${JSON.stringify(info.scenes)}, devices per scene ${JSON.stringify(info.devices)}`);
    await page.locator(".sinew-viewer").first().scrollIntoViewIfNeeded();
    const mid = Math.floor(info.frames / 2);
    await page.evaluate(() => window.sinewViewer.setFrame(0));
    const p0 = await canvasPixels(page, 0);
    await page.locator(".sinew-viewer canvas").first().screenshot({ path: path.join(SHOTS, "seed000_frame000.png") });
    // Move the slider as a user would (input event), then read the picture again.
    await page.evaluate((f) => { const s = document.querySelector(".sv-slider"); s.value = f; s.dispatchEvent(new Event("input")); }, mid);
    const frameNow = await page.evaluate(() => window.sinewViewer.frame);
    check(frameNow === mid, `slider moved the viewer to frame ${frameNow}`);
    const p1 = await canvasPixels(page, 0);
    await page.locator(".sinew-viewer canvas").first().screenshot({ path: path.join(SHOTS, `seed000_frame${String(mid).padStart(3, "0")}.png`) });
    const nb = nonBackground(p0);
    check(nb > 0.01 * p0.w * p0.h, `canvas draws ${nb} non-background pixels of ${p0.w * p0.h} at frame 0`);
    const nd = differing(p0, p1);
    check(nd > 500, `frames 0 and ${mid} differ in ${nd} pixels`);
    // Device endpoints vs the engine's attachment points.
    const ep = await page.evaluate(() => {
      const v = window.sinewViewer, out = [];
      v.setScene(1);
      const dev = v.header.scenes[1].devices[0];
      dev.check.forEach((c) => {
        v.setFrame(c.frame);
        const d = v.devicePaths(1, c.frame)[0];
        const eng = c.attachments;
        out.push({
          frame: c.frame, engine: eng, drawnFirst: d.points[0], drawnLast: d.points[d.points.length - 1], jsAttach: d.attachments,
          fround: eng.map((p) => p.map(Math.fround)),
          pxEngine: eng.map((p) => v.project(p)), pxDrawn: [v.project(d.points[0]), v.project(d.points[d.points.length - 1])],
        });
      });
      return out;
    });
    check(ep.length === 3, `engine attachment points exported at ${ep.length} frames (${ep.map((e) => e.frame).join(", ")})`);
    let worstJs = 0, worstPx = 0, cyanHits = 0, cyanTotal = 0;
    for (const e of ep) {
      await page.evaluate((f) => window.sinewViewer.setFrame(f), e.frame);
      const px = await canvasPixels(page, 0);
      const n = e.engine.length;
      const pairs = [[e.drawnFirst, e.fround[0]], [e.drawnLast, e.fround[n - 1]]].concat(e.jsAttach.map((a, k) => [a, e.fround[k]]));
      for (const [a, b] of pairs) for (let k = 0; k < 3; k++) worstJs = Math.max(worstJs, Math.abs(a[k] - b[k]));
      for (const [k, drawn] of [[0, e.pxDrawn[0]], [n - 1, e.pxDrawn[1]]]) {
        const pe = e.pxEngine[k];
        worstPx = Math.max(worstPx, Math.hypot(pe[0] - drawn[0], pe[1] - drawn[1]));
        // The attachment point is drawn as a cyan square centred there (9 px): the pixel under the
        // engine's projected point must be cyan.
        const x = Math.round(pe[0] * px.dpr - 0.5), y = Math.round(pe[1] * px.dpr - 0.5);
        let hit = false;
        for (let dy = -1; dy <= 1 && !hit; dy++) for (let dx = -1; dx <= 1 && !hit; dx++) {
          const i = 4 * ((y + dy) * px.w + (x + dx));
          const r = px.data[i], g = px.data[i + 1], b = px.data[i + 2];
          hit = r < 30 && Math.abs(g - 217) < 12 && Math.abs(b - 217) < 12;
        }
        cyanTotal++;
        if (hit) cyanHits++;
      }
    }
    check(worstJs === 0, `JS-side device endpoints and attachments equal the engine's points rounded to float32 (max difference ${worstJs})`);
    check(worstPx < 0.01, `projected drawn endpoints vs engine attachment points: max ${worstPx.toExponential(2)} px`);
    check(cyanHits === cyanTotal, `${cyanHits} of ${cyanTotal} engine endpoints land on drawn attachment (cyan) pixels`);
    await page.locator(".sinew-viewer canvas").first().screenshot({ path: path.join(SHOTS, "seed000_last_frame_best.png") });
    await page.evaluate(() => window.sinewViewer.setScene(0));
    await page.locator(".sinew-viewer canvas").first().screenshot({ path: path.join(SHOTS, "seed000_last_frame_no_device.png") });
    // Play/pause runs the animation.
    const before = await page.evaluate(() => { window.sinewViewer.setFrame(0); document.querySelector(".sv-play").click(); return window.sinewViewer.frame; });
    await page.waitForTimeout(400);
    const after = await page.evaluate(() => { document.querySelector(".sv-play").click(); return window.sinewViewer.frame; });
    check(after > before, `play advanced frames ${before} -> ${after}`);
    // Orbit with the mouse changes the picture.
    const box = await page.locator(".sinew-viewer canvas").first().boundingBox();
    const q0 = await canvasPixels(page, 0);
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width / 2 + 80, box.y + box.height / 2 + 20, { steps: 4 });
    await page.mouse.up();
    await page.mouse.wheel(0, -200);
    const q1 = await canvasPixels(page, 0);
    check(differing(q0, q1) > 500, "mouse orbit and zoom change the picture");
    await page.screenshot({ path: path.join(SHOTS, "seed000_report_page.png"), fullPage: false });
    await page.close();

    // ---- standalone view of the study output ----
    const sv = await open(ctx, "seed000_view.html", errors);
    const svp = await canvasPixels(sv.page, 0);
    check(nonBackground(svp) > 0.01 * svp.w * svp.h, "sinew view --study-output draws");
    await sv.page.close();

    // ---- arm26: bones only, then with meshes ----
    const bones = await open(ctx, "arm26_bones.html", errors);
    const bp = await canvasPixels(bones.page, 0);
    await bones.page.locator(".sinew-viewer canvas").first().screenshot({ path: path.join(SHOTS, "arm26_bones.png") });
    const bonesMesh = meshPixels(bp);
    check(nonBackground(bp) > 0.005 * bp.w * bp.h, `arm26 bones draw ${nonBackground(bp)} non-background pixels`);
    await bones.page.close();
    const meshes = await open(ctx, "arm26_meshes.html", errors);
    const nm = await meshes.page.evaluate(() => window.sinewViewer.meshes.length);
    check(nm === 4, `arm26 page holds ${nm} meshes (4 generated .vtp files)`);
    const mp = await canvasPixels(meshes.page, 0);
    await meshes.page.locator(".sinew-viewer canvas").first().screenshot({ path: path.join(SHOTS, "arm26_meshes.png") });
    const withMesh = meshPixels(mp);
    check(withMesh > 300 && withMesh > 20 * (bonesMesh + 1), `arm26 meshes render: ${withMesh} mesh-coloured pixels (${bonesMesh} without meshes)`);
    await meshes.page.close();
  } finally {
    await ctx.close();
    fs.rmSync(profile, { recursive: true, force: true });
  }
  check(errors.length === 0, `no console errors${errors.length ? ":\n  " + errors.join("\n  ") : ""}`);
  console.log(`screenshots in ${SHOTS}`);
  if (failures.length) {
    console.log(`${failures.length} check(s) failed`);
    process.exit(1);
  }
  console.log("all browser checks passed");
})().catch((e) => { console.error(e); process.exit(1); });
