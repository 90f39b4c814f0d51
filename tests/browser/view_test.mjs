#!/usr/bin/env node
/*
 * Headless check of an FBM viewer page (the HTML that `fbm` writes from
 * host-cli/src/report/view.html).
 *
 *   node view_test.mjs VIEW.html OUTDIR
 *
 * Loads the page in Chromium (playwright-core, the system's browser at
 * /usr/bin/chromium or $CHROMIUM) with software WebGL, and fails when:
 *   - the file names anything on the network ("http://", "https://", or any "//"),
 *   - the page logs a console error or warning, throws, or asks for anything
 *     that is not file: or data:,
 *   - the viewer does not report ready, or reports an error,
 *   - playing does not advance the frame, or frame 0 and the middle frame look the same,
 *   - the legend does not list every segment of the embedded data,
 *   - the WebGL canvas is blank (only its clear colour).
 * Writes OUTDIR/view-0.png (frame 0) and OUTDIR/view-1.png (middle frame) and
 * prints one JSON line of figures. Exit 0 on success, 1 on failure.
 */
import { chromium } from 'playwright-core';
import { PNG } from 'pngjs';
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

/* WebGL through ANGLE on SwiftShader (software Vulkan), checked with Debian's chromium 156.
   No --disable-gpu: with it the compositor is software too, every WebGL frame is read back,
   and ANGLE logs "GPU stall due to ReadPixels" console warnings on each draw. */
const CHROMIUM_ARGS = [
  '--no-sandbox',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--disable-default-apps',
  '--disable-extensions',
  '--use-gl=angle',
  '--use-angle=swiftshader',
  '--enable-unsafe-swiftshader',
];

function die(msg, figures) {
  if (figures) console.log(JSON.stringify({ ok: false, error: msg, ...figures }));
  console.error(`view_test: FAIL: ${msg}`);
  process.exit(1);
}

function decodePng(buf) {
  return PNG.sync.read(buf);
}

/* pixels whose RGB differ (any channel by more than `tol`) between two same-size images */
function diffPixels(a, b, box = null, tol = 0) {
  if (a.width !== b.width || a.height !== b.height) return Math.max(a.width * a.height, b.width * b.height);
  const x0 = box ? Math.max(0, Math.floor(box.x)) : 0, y0 = box ? Math.max(0, Math.floor(box.y)) : 0;
  const x1 = box ? Math.min(a.width, Math.ceil(box.x + box.width)) : a.width;
  const y1 = box ? Math.min(a.height, Math.ceil(box.y + box.height)) : a.height;
  let n = 0;
  for (let y = y0; y < y1; y++) {
    for (let x = x0; x < x1; x++) {
      const i = (y * a.width + x) * 4;
      if (Math.abs(a.data[i] - b.data[i]) > tol || Math.abs(a.data[i + 1] - b.data[i + 1]) > tol ||
          Math.abs(a.data[i + 2] - b.data[i + 2]) > tol) n++;
    }
  }
  return n;
}

/* the most frequent colour of an image and how many pixels differ from it */
function nonBackground(img, tol = 3) {
  const counts = new Map();
  for (let i = 0; i < img.data.length; i += 4 * 7) {
    const k = (img.data[i] << 16) | (img.data[i + 1] << 8) | img.data[i + 2];
    counts.set(k, (counts.get(k) || 0) + 1);
  }
  let bg = 0, best = -1;
  for (const [k, c] of counts) if (c > best) { best = c; bg = k; }
  const r = bg >> 16, g = (bg >> 8) & 255, b = bg & 255;
  let n = 0;
  for (let i = 0; i < img.data.length; i += 4) {
    if (Math.abs(img.data[i] - r) > tol || Math.abs(img.data[i + 1] - g) > tol || Math.abs(img.data[i + 2] - b) > tol) n++;
  }
  return { background: '#' + bg.toString(16).padStart(6, '0'), differing: n };
}

async function main() {
  const [htmlPath, outDir] = process.argv.slice(2);
  if (!htmlPath || !outDir) {
    console.error('usage: node view_test.mjs VIEW.html OUTDIR');
    process.exit(2);
  }
  const abs = path.resolve(htmlPath);
  if (!fs.existsSync(abs)) die(`no such file: ${abs}`);
  const html = fs.readFileSync(abs, 'utf8');

  /* 1. nothing in the file may name a network location */
  for (const bad of ['http://', 'https://', '//']) {
    const at = html.indexOf(bad);
    if (at >= 0) {
      const line = html.slice(0, at).split('\n').length;
      die(`the page contains "${bad}" (line ${line}: ${JSON.stringify(html.slice(Math.max(0, at - 30), at + 30))})`);
    }
  }
  const dataMatch = html.match(/<script type="application\/json" id="fbm-data">([\s\S]*?)<\/script>/);
  if (!dataMatch) die('the page has no <script type="application/json" id="fbm-data"> block');
  let data;
  try {
    data = JSON.parse(dataMatch[1]);
  } catch (e) {
    die(`the embedded data is not JSON (${e.message}); is this the template rather than a filled page?`);
  }
  fs.mkdirSync(outDir, { recursive: true });

  const problems = [];
  const blocked = [];
  /* launch() runs the browser on a fresh temporary profile of its own, removed on close */
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: CHROMIUM_ARGS,
  }).catch((e) => die(`could not start Chromium: ${e.message}`));

  const figures = {};
  let verdict = 0;
  try {
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, deviceScaleFactor: 1 });
    await context.route('**/*', (route) => {
      const u = route.request().url();
      if (u.startsWith('file:') || u.startsWith('data:')) return route.continue();
      blocked.push(u);
      return route.abort();
    });
    const page = await context.newPage();
    page.on('console', (m) => {
      const t = m.type();
      if (t === 'error' || t === 'warning' || t === 'warn') problems.push(`console ${t}: ${m.text()}`);
    });
    page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
    page.on('request', (r) => {
      const u = r.url();
      if (!u.startsWith('file:') && !u.startsWith('data:') && !blocked.includes(u)) blocked.push(u);
    });

    /* 4. load, wait until the first frame is drawn */
    const t0 = Date.now();
    await page.goto(pathToFileURL(abs).href, { waitUntil: 'load', timeout: 60000 });
    try {
      await page.waitForFunction(() => window.fbmView && (window.fbmView.ready || window.fbmView.error), null, { timeout: 30000 });
    } catch (e) {
      die('the viewer never reported ready (window.fbmView.ready)', { problems });
    }
    figures.load_ms = Date.now() - t0;
    const err = await page.evaluate(() => window.fbmView.error);
    if (err) die(`the viewer reported an error: ${err}`, { problems });
    const frames = await page.evaluate(() => window.fbmView.frames);
    figures.frames = frames;
    if (frames !== data.frames) die(`fbmView.frames is ${frames}, the data says ${data.frames}`);

    await page.evaluate(() => window.fbmView.setFrame(0));
    await page.mouse.move(1, 1);
    const shot0 = await page.screenshot({ path: path.join(outDir, 'view-0.png') });

    /* the WebGL canvas is not blank: read its drawing buffer right after a synchronous draw */
    const canvasPng = await page.evaluate(() => {
      window.fbmView.setFrame(window.fbmView.frame());
      const c = document.getElementById('gl') || document.querySelector('canvas');
      return c ? c.toDataURL('image/png') : null;
    });
    if (!canvasPng) die('the page has no canvas');
    const canvasImg = decodePng(Buffer.from(canvasPng.split(',')[1], 'base64'));
    const nb = nonBackground(canvasImg);
    figures.canvas_background = nb.background;
    figures.canvas_drawn_pixels = nb.differing;
    if (nb.differing < 50) die(`the WebGL canvas is blank (${nb.differing} pixels differ from ${nb.background})`, figures);

    /* play about one second */
    const before = await page.evaluate(() => window.fbmView.frame());
    await page.evaluate(() => window.fbmView.play());
    const playingNow = await page.evaluate(() => window.fbmView.playing());
    await page.waitForTimeout(1000);
    await page.evaluate(() => window.fbmView.pause());
    const after = await page.evaluate(() => window.fbmView.frame());
    const stillPlaying = await page.evaluate(() => window.fbmView.playing());
    figures.frames_advanced = (after - before + frames) % Math.max(frames, 1);
    figures.expected_advance = Math.round((data.rate || 100) / (data.decimated || 1));
    if (!playingNow) die('fbmView.play() did not start playback', figures);
    if (stillPlaying) die('fbmView.pause() did not stop playback', figures);
    if (frames > 1 && figures.frames_advanced === 0) die('playing for 1 s did not advance the frame', figures);

    /* space toggles playback */
    await page.locator('#gl').focus().catch(() => {});
    await page.keyboard.press('Space');
    const spaceOn = await page.evaluate(() => window.fbmView.playing());
    await page.keyboard.press('Space');
    const spaceOff = await page.evaluate(() => window.fbmView.playing());
    if (frames > 1 && (!spaceOn || spaceOff)) die('the space bar does not toggle playback', figures);

    /* middle frame */
    const mid = Math.floor(frames / 2);
    await page.evaluate((i) => window.fbmView.setFrame(i), mid);
    const atMid = await page.evaluate(() => window.fbmView.frame());
    if (atMid !== mid) die(`setFrame(${mid}) left the frame at ${atMid}`, figures);
    const shot1 = await page.screenshot({ path: path.join(outDir, 'view-1.png') });
    const img0 = decodePng(shot0), img1 = decodePng(shot1);
    figures.differing_pixels = diffPixels(img0, img1);
    const box = await page.locator('#gl').boundingBox().catch(() => null);
    figures.view_differing_pixels = box ? diffPixels(img0, img1, box) : figures.differing_pixels;
    if (frames > 1 && figures.differing_pixels === 0) die('frame 0 and the middle frame look the same', figures);
    if (frames > 1 && figures.view_differing_pixels === 0) die('the 3-D view of frame 0 and of the middle frame are the same', figures);

    /* 5. the legend lists every segment */
    const segs = Array.isArray(data.segments) ? data.segments.length : 0;
    figures.segments = segs;
    figures.legend_rows = await page.locator('#legend .seg-row').count();
    if (figures.legend_rows !== segs) die(`the legend has ${figures.legend_rows} segment rows, the data ${segs} segments`, figures);

    /* let the page settle, then take the verdict on console messages before the benchmark */
    await page.waitForTimeout(200);
    verdict = problems.length;

    /* time to show a frame (geometry, buffer uploads, GL calls) over 100 setFrame calls in one
       task. Not a check: 100 draws without presenting make ANGLE's Vulkan back end log
       "Running out of reserved outsideRenderPass queueSerial" performance notes, which one draw
       per animation frame (normal use) never does; they are counted apart. */
    figures.set_frame_ms = await page.evaluate(() => {
      const v = window.fbmView, n = v.frames;
      const t = performance.now();
      for (let i = 0; i < 100; i++) v.setFrame(Math.floor((i * 7919) % Math.max(n, 1)));
      return Math.round(((performance.now() - t) / 100) * 1000) / 1000;
    });

    await page.waitForTimeout(200);
    figures.benchmark_driver_notes = problems.length - verdict;
    problems.length = verdict;
    await context.close();
  } finally {
    await browser.close().catch(() => {});
  }

  figures.console_errors = problems.length;
  figures.blocked_requests = blocked.length;
  if (problems.length) die(`the page logged ${problems.length} problem(s): ${problems.slice(0, 5).join(' | ')}`, figures);
  if (blocked.length) die(`the page asked for ${blocked.length} non-local resource(s): ${blocked.slice(0, 5).join(', ')}`, figures);
  console.log(JSON.stringify({ ok: true, file: path.basename(abs), ...figures }));
}

main().catch((e) => die(e && e.stack ? e.stack : String(e)));
