// Load time and frames per second of the viewer in headless Chromium (software WebGL), on a
// page that is already being served:
//   node web/tools/measure.mjs URL [seconds] [width] [height]
// Load time: from navigation to the page's `ready` (model fetched, parsed, mixed, first frame
// drawn). FPS: requestAnimationFrame callbacks per second while the camera orbits the model
// every frame, so every frame is a full redraw.
import { launchBrowser } from '../tests/helpers.mjs';

const [url, seconds = '10', width = '1280', height = '720'] = process.argv.slice(2);
if (!url) {
  console.error('usage: node web/tools/measure.mjs URL [seconds] [width] [height]');
  process.exit(2);
}
const browser = await launchBrowser();
try {
  const page = await browser.newPage({ viewport: { width: Number(width), height: Number(height) } });
  const t0 = Date.now();
  await page.goto(url);
  await page.evaluate(() => window.radiosityViewer.ready);
  const loadS = (Date.now() - t0) / 1000;
  const inPage = await page.evaluate(() => window.radiosityViewerLoadSeconds);
  const fps = await page.evaluate((s) => new Promise((done) => {
    const v = window.radiosityViewer;
    const start = performance.now();
    let frames = 0;
    const step = (now) => {
      const a = (now - start) / 1000;
      // A circle around the initial view's target, 1/8 turn per second.
      v.setView({ eye: [3 * Math.cos(a * Math.PI / 4), 1.5, 3 * Math.sin(a * Math.PI / 4)], target: [0, 0.5, 0] });
      frames += 1;
      if (now - start < 1000 * s) requestAnimationFrame(step);
      else done(frames / ((now - start) / 1000));
    };
    requestAnimationFrame(step);
  }), Number(seconds));
  const hud = await page.textContent('#hud');
  console.log(JSON.stringify({ url, viewport: [Number(width), Number(height)], load_s: loadS,
    load_in_page_s: inPage, fps, hud }, null, 1));
} finally {
  await browser.close();
}
