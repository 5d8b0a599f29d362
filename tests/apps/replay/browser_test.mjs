// Opens a replay page in headless Chromium (Debian's package) and checks that it loads
// without console errors, that a screenshot shows the UVs where the viewer projects them,
// and that play and the time slider move through the frames.
// With SENSED.html (a run with world.sensing_map), also that the station's sensed map is drawn
// cell by cell as the station learnt it and that its layer toggles.
// Usage: node browser_test.mjs PAGE.html SCREENSHOT.png [SENSED.html]
import { createRequire } from 'node:module';
import { fileURLToPath, pathToFileURL } from 'node:url';
import path from 'node:path';
import fs from 'node:fs';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '../../../apps/replay/package.json'));
const { chromium } = require('playwright-core');

const [pagePath, shotPath, sensedPath] = process.argv.slice(2);
if (!pagePath || !shotPath) {
  console.error('usage: node browser_test.mjs PAGE.html SCREENSHOT.png');
  process.exit(2);
}
const failures = [];
const t0 = Date.now();
const check = (ok, what) => {
  console.log((ok ? 'ok   ' : 'FAIL ') + what + `  [${((Date.now() - t0) / 1000).toFixed(1)} s]`);
  if (!ok) failures.push(what);
};

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
         '--disable-component-update', '--disable-sync', '--disable-default-apps'],
});
try {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, offline: true });
  const page = await context.newPage();
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push('console: ' + m.text()); });
  page.on('pageerror', (e) => errors.push('page error: ' + e.message));
  page.on('requestfailed', (r) => errors.push('request failed: ' + r.url()));
  await page.goto(pathToFileURL(path.resolve(pagePath)).href);
  await page.waitForFunction(() => window.vmcsReplay && window.vmcsReplay.ready, null, { timeout: 60000 });
  const info = await page.evaluate(() => ({ frames: window.vmcsReplay.numFrames, uvs: window.vmcsReplay.numUvs }));
  check(info.frames > 2 && info.uvs > 0, `page decoded ${info.frames} frames of ${info.uvs} UVs`);

  // A frame in the middle of the mission, drawn and captured.
  const mid = Math.floor(info.frames / 2);
  await page.evaluate((f) => window.vmcsReplay.setFrame(f), mid);
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const full = await page.screenshot({ path: shotPath });
  // The UV check looks at the UVs alone (obstacles, targets and labels may cover them).
  await page.evaluate(() => window.vmcsReplay.setLayers({ labels: false, obstacles: false, targets: false, links: false, trails: false }));
  const shot = await page.screenshot();
  await page.evaluate(() => window.vmcsReplay.setLayers({ labels: true, obstacles: true, targets: true, links: true, trails: true }));
  const uvs = await page.evaluate(() => {
    const out = [];
    for (let i = 0; i < window.vmcsReplay.numUvs; i++) out.push({ p: window.vmcsReplay.uvScreen(i), c: window.vmcsReplay.uvColor(i) });
    return out;
  });
  // Decode the screenshot in the browser (canvas) and look for UV-coloured pixels.
  const analysis = await page.evaluate(async ({ png, fullPng, uvs }) => {
    const pixels = async (b64png) => {
      const img = new Image();
      img.src = 'data:image/png;base64,' + b64png;
      await img.decode();
      const cv = document.createElement('canvas');
      cv.width = img.width; cv.height = img.height;
      const g = cv.getContext('2d');
      g.drawImage(img, 0, 0);
      return { c: cv, d: g.getImageData(0, 0, cv.width, cv.height).data };
    };
    const all = (await pixels(fullPng)).d;
    let differ = 0;
    for (let k = 0; k < all.length; k += 4) {
      if (Math.abs(all[k] - 0xf4) + Math.abs(all[k + 1] - 0xf4) + Math.abs(all[k + 2] - 0xf0) > 30) differ++;
    }
    const { c, d } = await pixels(png);
    // UVs are drawn unlit in their load colour: look for that colour around the projected centre.
    const hex = (s) => [parseInt(s.slice(1, 3), 16), parseInt(s.slice(3, 5), 16), parseInt(s.slice(5, 7), 16)];
    let seen = 0, onScreen = 0;
    const scale = c.width / window.innerWidth;
    for (const u of uvs) {
      if (!u.p) continue;
      const x0 = Math.round(u.p[0] * scale), y0 = Math.round(u.p[1] * scale);
      if (x0 < 0 || y0 < 0 || x0 >= c.width || y0 >= c.height) continue;
      onScreen++;
      const want = hex(u.c);
      const uvLike = (r, gg, b) => Math.abs(r - want[0]) + Math.abs(gg - want[1]) + Math.abs(b - want[2]) < 40;
      let found = false;
      for (let dy = -3; dy <= 3 && !found; dy++) {
        for (let dx = -3; dx <= 3 && !found; dx++) {
          const x = x0 + dx, y = y0 + dy;
          if (x < 0 || y < 0 || x >= c.width || y >= c.height) continue;
          const k = 4 * (y * c.width + x);
          found = uvLike(d[k], d[k + 1], d[k + 2]);
        }
      }
      if (found) seen++;
    }
    return { width: c.width, height: c.height, share: differ / (c.width * c.height), seen, onScreen };
  }, { png: shot.toString('base64'), fullPng: full.toString('base64'), uvs });
  check(analysis.width >= 1280 && analysis.height >= 800, `screenshot ${analysis.width} x ${analysis.height}`);
  check(analysis.share > 0.02, `non-background pixel share ${(100 * analysis.share).toFixed(1)}% (> 2%)`);
  check(analysis.onScreen > 0 && analysis.seen >= 0.8 * analysis.onScreen,
        `pixels of the UV's load colour at ${analysis.seen} of ${analysis.onScreen} projected UV positions (>= 80%)`);

  // Time slider and playback.
  await page.$eval('#slider', (s) => { s.value = '1'; s.dispatchEvent(new Event('input')); });
  check(await page.evaluate(() => window.vmcsReplay.frame()) === 1, 'time slider selects frame 1');
  await page.evaluate(() => { document.getElementById('speed').value = '10'; window.vmcsReplay.play(); });
  // Software WebGL under a loaded CI machine can take seconds per drawn frame: wait for
  // playback to move rather than for a fixed time.
  await page.waitForFunction(() => window.vmcsReplay.frame() > 1, null, { timeout: 30000, polling: 200 }).catch(() => {});
  const after = await page.evaluate(() => window.vmcsReplay.frame());
  check(after > 1, `playback advanced to frame ${after}`);
  check(await page.evaluate(() => window.vmcsReplay.sensedTotal) === 0, 'no sensed map in a run without one');
  check(await page.evaluate(() => window.vmcsReplay.routesTotal) === 0, 'no planned routes in a vmcs run');
  check(await page.evaluate(() => getComputedStyle(document.getElementById('routes-layer')).display) === 'none',
        'its routes switch is hidden');
  check(await page.evaluate(() => getComputedStyle(document.getElementById('sensed-layer')).display) === 'none',
        'its sensed-map switch is hidden');

  if (sensedPath) {
    await page.goto(pathToFileURL(path.resolve(sensedPath)).href);
    await page.waitForFunction(() => window.vmcsReplay && window.vmcsReplay.ready, null, { timeout: 60000 });
    const s = await page.evaluate(() => {
      const r = window.vmcsReplay, out = { total: r.sensedTotal, byFrame: [] };
      for (const f of [0, Math.floor(r.numFrames / 2), r.numFrames - 1]) { r.setFrame(f); out.byFrame.push(r.sensedShown()); }
      r.setLayers({ sensed: false });
      out.hidden = r.sensedShown();
      r.setLayers({ sensed: true });
      return out;
    });
    check(s.total > 0, `sensed page holds ${s.total} cells of the station's map`);
    check(s.byFrame[0] <= s.byFrame[1] && s.byFrame[1] <= s.byFrame[2] && s.byFrame[2] === s.total && s.byFrame[0] < s.total,
          `the sensed map grows over the run: ${s.byFrame.join(' -> ')} cells drawn`);
    check(s.hidden === 0, 'its layer switch hides it');
    // The same run is centralized-ompl: its planned routes are drawn, and their switch hides them.
    const rt = await page.evaluate(() => {
      const r = window.vmcsReplay;
      r.setFrame(r.numFrames - 1);
      const out = { total: r.routesTotal, shown: r.routesShown() };
      r.setLayers({ routes: false });
      out.hidden = r.routesShown();
      r.setLayers({ routes: true });
      out.info = document.getElementById('info').textContent;
      return out;
    });
    check(rt.total > 0 && rt.shown > 0, `planned routes drawn: ${rt.shown} segments of ${rt.total} plans`);
    check(rt.hidden === 0, 'the routes switch hides them');
    check(rt.info.includes('routes planned ' + rt.total), 'the info line counts the plans');
  }
  check(errors.length === 0, 'no console errors' + (errors.length ? ': ' + errors.join(' | ') : ''));
} finally {
  await browser.close();
}
if (failures.length) {
  console.error(`${failures.length} check(s) failed`);
  process.exit(1);
}
console.log('replay page OK: ' + shotPath);
