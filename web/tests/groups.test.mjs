// Relighting: the two-group scene (tests/scenes/two-groups.json: the Cornell box's ceiling
// lamp in group "ceiling", the short block's top as a second lamp in group "block"). Mixing
// with dimmers must follow the engine's linear prediction B = Σ w_g B_g, in the pixels and in
// the picked surface's radiosity.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import {
  startView, launchBrowser, openViewer, readPixels, linearInterval, fetchGltfJson,
} from './helpers.mjs';

let server; let browser; let page; let gltf;
before(async () => {
  server = await startView('web/tests/scenes/two-groups.json', ['--quality', 'draft']);
  browser = await launchBrowser();
  // Wide enough that the canvas's centre is not under the control panel (280 px on the left).
  ({ page } = await openViewer(browser, server.url, { width: 900, height: 600 }));
  gltf = await fetchGltfJson(server.url);
  // A darker exposure keeps most pixels of the brightest mix (1, 2) below the clamp.
  await page.evaluate(() => window.radiosityViewer.setExposure(-2));
});
after(async () => {
  await browser?.close();
  await server?.stop();
});

const weigh = async ([a, b]) => {
  await page.evaluate(([x, y]) => {
    window.radiosityViewer.setGroupWeight(0, x);
    window.radiosityViewer.setGroupWeight(1, y);
  }, [a, b]);
};

test('the scene has two light groups, in the model and in the page', async () => {
  const groups = gltf.asset?.extras?.radiosity?.groups;
  assert.ok(Array.isArray(groups), 'model.glb has asset.extras.radiosity.groups');
  assert.deepEqual(groups.map((g) => g.name).sort(), ['block', 'ceiling']);
  const shown = await page.evaluate(() => window.radiosityViewer.groups());
  assert.equal(shown.length, 2);
  assert.deepEqual(shown.map((g) => g.name), groups.map((g) => g.name));
});

test('pixels of a mix are the linear mix of the single-group images', async () => {
  await weigh([1, 0]);
  const g0 = await readPixels(page);
  await weigh([0, 1]);
  const g1 = await readPixels(page);
  for (const [a, b] of [[0, 2], [1, 2]]) {
    await weigh([a, b]);
    const mix = await readPixels(page);
    let checked = 0; const bad = [];
    for (let i = 0; i < mix.data.length; i += 4) {
      for (let c = 0; c < 3; c++) {
        const m = mix.data[i + c];
        // Clamped at 1, or possibly at 0: a group's share may dip below 0 at a boundary
        // vertex (docs/viewer.md) and a single group's image then shows 0, not the share.
        const clamped = (v) => v >= 254 || v === 0;
        if (clamped(m) || clamped(g0.data[i + c]) || clamped(g1.data[i + c])) continue;
        const [lo0, hi0] = linearInterval(g0.data[i + c]);
        const [lo1, hi1] = linearInterval(g1.data[i + c]);
        const [lo, hi] = linearInterval(m);
        checked += 1;
        // Interval arithmetic: the prediction's range from the two quantised inputs must meet
        // the mix's own code's range.
        if (a * hi0 + b * hi1 < lo || a * lo0 + b * lo1 > hi) bad.push({ pixel: i / 4, c, m, g0: g0.data[i + c], g1: g1.data[i + c] });
      }
    }
    assert.ok(checked > 10000, `weights (${a}, ${b}): only ${checked} unclamped values`);
    assert.deepEqual(bad.slice(0, 5), [], `weights (${a}, ${b}): ${bad.length} of ${checked} values off the linear mix`);
  }
});

test('the picked surface shows Σ w_g × its per-group radiosity from the model', async () => {
  const surfaces = gltf.asset.extras.radiosity.surfaces;
  assert.ok(surfaces?.length > 0, 'the model lists its surfaces');
  // The back wall, ahead of the default camera and right of the panel: click it there.
  await page.evaluate(() => window.radiosityViewer.setView({ eye: [0.278, 0.273, -0.8], target: [0.278, 0.273, 0] }));
  const box = await page.locator('#view canvas').boundingBox();
  for (const w of [[1, 0], [0, 2], [1, 2]]) {
    await weigh(w);
    await page.mouse.click(box.x + box.width * 0.62, box.y + box.height * 0.35);
    const index = Number(await page.getAttribute('#pick-name', 'data-index'));
    const shown = JSON.parse(await page.getAttribute('#pick-radiosity', 'data-value'));
    const s = surfaces[index];
    assert.ok(s, `picked surface index ${index}`);
    assert.equal(s.group_radiosity_w_m2.length, 2);
    const expected = [0, 1, 2].map((c) => w[0] * s.group_radiosity_w_m2[0][c] + w[1] * s.group_radiosity_w_m2[1][c]);
    expected.forEach((e, c) => assert.ok(Math.abs(shown[c] - e) <= 1e-9 + 1e-6 * Math.abs(e),
      `weights ${w}: ${s.name} channel ${c} shows ${shown[c]}, expected ${e}`));
    // And the panel's text says the same number (four significant digits).
    const text = await page.textContent('#pick-radiosity');
    assert.match(text, /W\/m²/);
    assert.ok(Math.abs(Number(text.split(',')[0]) - expected[0]) <= 5e-4 * Math.abs(expected[0]) + 1e-12, text);
  }
});
