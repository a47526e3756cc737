// Watching the solve: under `radiosity view --solver progressive` the server pushes frames
// (./events) and radiance (./radiance.bin); the page's residual must fall and its image change.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startView, launchBrowser, openViewer, readPixels, meanAbsDiff } from './helpers.mjs';

let server; let browser; let page; let initial;
before(async () => {
  // The draft Cornell box converges in a few thousand shots, in about a second, before the
  // page has even loaded. A frame every 2 shots (each one mapped onto the vertices and sent)
  // and a tight tolerance stretch the solve to some 20 s on a 2-core machine, long enough
  // for the page, which loads while it runs, to watch the residual fall.
  server = await startView('scenes/cornell.json',
    ['--quality', 'draft', '--solver', 'progressive', '--tolerance', '1e-7', '--frame-shots', '2']);
  browser = await launchBrowser();
  ({ page } = await openViewer(browser, server.url));
  // The first image: the model file (frame 0, the emitters' own light and the ambient term),
  // or an early live frame if one came in while the page loaded.
  initial = await readPixels(page);
});
after(async () => {
  await browser?.close();
  await server?.stop();
});

const progress = () => page.evaluate(() => window.radiosityViewer.progress());

test('the residual reported by the page falls and the image follows the solve', async () => {
  const seen = [];
  const deadline = Date.now() + 1000 * Number(process.env.RADIOSITY_PROGRESSIVE_TIMEOUT_S ?? 300);
  // Until the solve says it converged, or stops sending frames (an end state short of the
  // tolerance, e.g. its shot limit, is still an end).
  let lastChange = Date.now();
  for (;;) {
    const p = await progress();
    if (p.residual != null && (seen.length === 0 || p.frames > seen[seen.length - 1].frames)) {
      seen.push(p);
      lastChange = Date.now();
    }
    if (p.converged || Date.now() > deadline || Date.now() - lastChange > 30000) break;
    await new Promise((r) => setTimeout(r, 100));
  }
  assert.ok(seen.length >= 3, `the page saw ${seen.length} frames (${JSON.stringify(seen)})`);
  const first = seen[0]; const last = seen[seen.length - 1];
  assert.ok(last.shots > first.shots, `shots ${first.shots} → ${last.shots}`);
  assert.ok(last.residual < first.residual, `residual ${first.residual} → ${last.residual}`);
  // Not frame by frame: a norm of the unshot radiosity may rise for a moment when a large
  // patch shoots into many small ones; over the solve it falls.
  // The radiance of the last frame arrives after its event: wait for it, then compare.
  await page.waitForFunction((n) => window.radiosityViewer.progress().radianceFrame >= n, last.frame);
  const final = await readPixels(page);
  const diff = meanAbsDiff(initial, final);
  assert.ok(diff > 1, `the image changed by ${diff} codes from the page's first image to the end`);
  // The HUD and the plot say the same as the hook.
  assert.equal(await page.textContent('#shots'), String(last.shots));
  assert.equal(await page.isVisible('#plot'), true);
});
