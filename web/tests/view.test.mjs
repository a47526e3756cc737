// The Cornell box in `radiosity view`: the page draws something, the camera moves it, and the
// exposure and false-colour controls do what they say, checked numerically on read-back pixels.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import {
  repoRoot, startView, launchBrowser, openViewer, readPixels, meanAbsDiff, linearInterval,
} from './helpers.mjs';

let server; let browser; let page; let errors;
before(async () => {
  server = await startView('scenes/cornell.json', ['--quality', 'draft']);
  browser = await launchBrowser();
  ({ page, errors } = await openViewer(browser, server.url));
});
after(async () => {
  await browser?.close();
  await server?.stop();
});

const luminance = (d, i) => 0.2126 * d[i] + 0.7152 * d[i + 1] + 0.0722 * d[i + 2];

test('the canvas is not blank', async () => {
  const img = await readPixels(page);
  let sum = 0; let sum2 = 0; const levels = new Set();
  const n = img.width * img.height;
  for (let i = 0; i < img.data.length; i += 4) {
    const y = luminance(img.data, i);
    sum += y; sum2 += y * y; levels.add(img.data[i] << 16 | img.data[i + 1] << 8 | img.data[i + 2]);
  }
  const variance = sum2 / n - (sum / n) ** 2;
  assert.ok(variance > 100, `pixel luminance variance ${variance} (codes²): the image is nearly flat`);
  assert.ok(levels.size > 50, `only ${levels.size} distinct colours`);
  assert.deepEqual(errors, []);
});

test('moving the camera changes the image', async () => {
  const front = { eye: [0.278, 0.273, -0.8], target: [0.278, 0.273, 0] };
  const corner = { eye: [0.1, 0.45, -0.3], target: [0.4, 0.1, 0.5] };
  const view = (v) => page.evaluate((w) => window.radiosityViewer.setView(w), v);
  await view(front);
  const before = await readPixels(page);
  await view(corner);
  const moved = await readPixels(page);
  const diff = meanAbsDiff(before, moved);
  assert.ok(diff > 5, `mean difference ${diff} codes after moving the camera`);
  await view(front);
  const back = await readPixels(page);
  assert.ok(meanAbsDiff(before, back) < 0.5, 'the same view again gives the same image');
});

// The exposure slider as a user moves it: its input event.
const slide = (stops) => page.evaluate((s) => {
  const el = document.getElementById('exposure');
  el.value = String(s);
  el.dispatchEvent(new Event('input'));
}, stops);

test('exposure +1 stop doubles every non-clamped linear pixel value', async () => {
  await slide(-1);
  const base = await readPixels(page);
  await slide(0);
  const brighter = await readPixels(page);
  let checked = 0; const bad = [];
  for (let i = 0; i < base.data.length; i += 4) {
    for (let c = 0; c < 3; c++) {
      const a = base.data[i + c]; const b = brighter.data[i + c];
      // Skip clamped values and the darkest codes (a code's relative width is large there).
      if (b >= 254 || a < 20) continue;
      const [alo, ahi] = linearInterval(a);
      const [blo, bhi] = linearInterval(b);
      checked += 1;
      if (2 * ahi < blo || 2 * alo > bhi) bad.push({ pixel: i / 4, c, a, b });
    }
  }
  assert.ok(checked > 10000, `only ${checked} channel values to compare`);
  assert.deepEqual(bad.slice(0, 5), [], `${bad.length} of ${checked} values are not ×2 within quantisation`);
});

test('false colour shows the colour map with a log W/m² scale that fits the model', async () => {
  const normal = await readPixels(page);
  await page.click('#false-colour');
  const fc = await readPixels(page);
  assert.ok(meanAbsDiff(normal, fc) > 5, 'false colour changed the image');
  assert.equal(await page.isVisible('#colour-bar'), true);
  const scale = await page.evaluate(() => window.radiosityViewer.falseColourScale());
  assert.equal(scale.log, true);
  assert.ok(Math.abs(scale.max / scale.min - 1000) < 1e-6, `the bar spans ${scale.max / scale.min}`);
  // The top of the bar is the brightest vertex's radiosity: the Cornell box's lamp, which
  // reflects nothing, so its radiosity is its exitance from the scene file, luminance-weighted.
  const scene = JSON.parse(readFileSync(resolve(repoRoot, 'scenes/cornell.json'), 'utf8'));
  const e = scene.materials.light.emission;
  const lamp = 0.2126 * e[0] + 0.7152 * e[1] + 0.0722 * e[2];
  assert.ok(Math.abs(scale.max / lamp - 1) < 0.01, `top of the bar ${scale.max} W/m², the lamp ${lamp} W/m²`);
  const labels = await page.$$eval('#colour-bar-labels span', (s) => s.map((e) => [e.textContent, Number(e.dataset.value)]));
  assert.equal(labels.length, 4);
  labels.forEach(([text]) => assert.match(text, /^[\d.e+-]+ W\/m²$/, text));
  assert.ok(Math.abs(labels[0][1] - scale.max) < 1e-9 * scale.max, 'the top label is the scale maximum');
  assert.match(await page.textContent('#colour-bar-title'), /log/);
  // The brightest pixel in the normal view (the lamp) is at the top of the colour map, and a
  // sRGB-white lamp is not viridis-yellow by accident: the top of viridis is (253, 231, 37).
  let brightest = 0;
  for (let i = 4; i < normal.data.length; i += 4) {
    if (luminance(normal.data, i) > luminance(normal.data, brightest)) brightest = i;
  }
  const top = Array.from(fc.data.subarray(brightest, brightest + 3));
  assert.ok(Math.abs(top[0] - 253) < 12 && Math.abs(top[1] - 231) < 12 && top[2] < 80, `the lamp shows ${top}`);
  await page.click('#false-colour');
  assert.ok(meanAbsDiff(normal, await readPixels(page)) < 0.5, 'turning false colour off restores the image');
});

test('the walk moves at its speed in metres per second, at its eye height', async () => {
  await page.evaluate(() => window.radiosityViewer.setView({ eye: [0.278, 0.4, -0.8], target: [0.278, 0.4, 0] }));
  await page.click('#walk');
  await page.waitForFunction(() => document.pointerLockElement !== null);
  const camera = async () => {
    await page.waitForTimeout(600); // the HUD updates twice a second
    const m = (await page.textContent('#hud')).match(/walking ([\d.]+) m\/s, eye ([\d.]+) m; camera at \(([-\d.]+), ([-\d.]+), ([-\d.]+)\) m/);
    assert.ok(m, 'the HUD shows the walk');
    return m.slice(1).map(Number);
  };
  const [speed, eye, x0, y0, z0] = await camera();
  // Nothing is below the eye in front of the open box: the floor is the model's lowest point, y = 0.
  assert.ok(Math.abs(y0 - eye) < 0.011, `eye at y ${y0}, eye height ${eye}`);
  const t0 = Date.now();
  await page.keyboard.down('KeyW');
  await page.waitForTimeout(1000);
  await page.keyboard.up('KeyW');
  const held = (Date.now() - t0) / 1000;
  const [, , x1, y1, z1] = await camera();
  const walked = Math.hypot(x1 - x0, z1 - z0);
  assert.ok(z1 > z0 && Math.abs(x1 - x0) < 0.05, `walked forward (+z) from ${z0} to ${z1}`);
  assert.ok(walked > 0.5 * speed * held && walked < 1.5 * speed * held,
    `walked ${walked} m in ${held} s at ${speed} m/s`);
  assert.ok(Math.abs(y1 - y0) < 0.011, 'the eye height stayed');
  await page.keyboard.press('Escape');
});
