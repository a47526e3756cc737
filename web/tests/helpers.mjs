// Shared by the browser tests: start `radiosity view --no-open --port 0`, launch Debian's
// headless Chromium through playwright-core (which downloads no browser of its own), open the
// page and read its pixels back through the page's test hook (window.radiosityViewer).
import { spawn } from 'node:child_process';
import { existsSync } from 'node:fs';
import { dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

export const repoRoot = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
export const radiosityBin = process.env.RADIOSITY_BIN ?? resolve(repoRoot, 'target/release/radiosity');
export const chromiumPath = process.env.CHROMIUM ?? '/usr/bin/chromium';
// A solve before the server prints its URL; generous, the machine may be shared and slow.
const startTimeoutMs = 1000 * Number(process.env.RADIOSITY_VIEW_TIMEOUT_S ?? 600);

/** Starts `radiosity view SCENE --no-open --port 0 ARGS…`; resolves to {url, stop}. */
export function startView(scene, args = []) {
  if (!existsSync(radiosityBin)) {
    throw new Error(`${radiosityBin} does not exist: cargo build --release -p radiosity-cli, or set RADIOSITY_BIN`);
  }
  const child = spawn(radiosityBin, ['view', scene, '--no-open', '--port', '0', ...args],
    { cwd: repoRoot, stdio: ['ignore', 'pipe', 'pipe'] });
  let stderr = '';
  child.stderr.on('data', (d) => { stderr += d; });
  const stop = () => new Promise((done) => {
    if (child.exitCode !== null || child.signalCode !== null) return done();
    child.once('exit', () => done());
    child.kill('SIGTERM');
  });
  return new Promise((resolveUrl, reject) => {
    let stdout = '';
    const timer = setTimeout(() => {
      stop();
      reject(new Error(`radiosity view printed no URL in ${startTimeoutMs / 1000} s; stderr:\n${stderr}`));
    }, startTimeoutMs);
    child.stdout.on('data', (d) => {
      stdout += d;
      const m = stdout.match(/http:\/\/127\.0\.0\.1:\d+\//);
      if (m) { clearTimeout(timer); resolveUrl({ url: m[0], stop, stdout }); }
    });
    child.on('exit', (code, signal) => {
      clearTimeout(timer);
      reject(new Error(`radiosity view exited (${code ?? signal}) before printing its URL; stderr:\n${stderr}`));
    });
  });
}

/** Headless Debian Chromium; WebGL goes through SwiftShader (there is no GPU). */
export async function launchBrowser() {
  if (!existsSync(chromiumPath)) throw new Error(`${chromiumPath} missing: apt-get install chromium`);
  // playwright's launch() makes a fresh temporary profile (--user-data-dir) itself.
  return chromium.launch({
    executablePath: chromiumPath,
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
}

/**
 * Opens the viewer and waits for its first frame. Antialiasing off: the pixel arithmetic below
 * needs every pixel to be one fragment's tone-mapped value, not a blend of encoded samples.
 */
export async function openViewer(browser, url, { width = 480, height = 360 } = {}) {
  const page = await browser.newPage({ viewport: { width, height } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e));
  // On a timeout, say which requests the server left unanswered (the page cannot load
  // without every module).
  const pending = new Set();
  page.on('request', (r) => pending.add(r.url()));
  page.on('requestfinished', (r) => pending.delete(r.url()));
  page.on('requestfailed', (r) => pending.delete(r.url()));
  try {
    await page.goto(`${url}?antialias=0`);
    await page.evaluate(() => window.radiosityViewer.ready);
  } catch (e) {
    throw new Error(`${e.message}\nrequests still unanswered: ${[...pending].join(', ') || 'none'}`, { cause: e });
  }
  return { page, errors };
}

/** The hook's readPixels as {width, height, data: Uint8Array} (base64 across the wire). */
export async function readPixels(page) {
  const { width, height, b64 } = await page.evaluate(() => {
    const { width, height, data } = window.radiosityViewer.readPixels();
    let s = '';
    for (let i = 0; i < data.length; i += 0x8000) s += String.fromCharCode(...data.subarray(i, i + 0x8000));
    return { width, height, b64: btoa(s) };
  });
  return { width, height, data: new Uint8Array(Buffer.from(b64, 'base64')) };
}

/** The inverse sRGB curve (IEC 61966-2-1) of an 8-bit code, possibly fractional. */
export function decodeSrgb(code) {
  const v = Math.min(Math.max(code, 0), 255) / 255;
  return v <= 0.04045 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4;
}

/** The linear interval an 8-bit code stands for (± half a code: the encoder rounds). */
export const linearInterval = (code) => [decodeSrgb(code - 0.5), decodeSrgb(code + 0.5)];

/** Mean absolute difference of two RGBA8 images' RGB channels, in codes. */
export function meanAbsDiff(a, b) {
  let sum = 0;
  for (let i = 0; i < a.data.length; i += 4) {
    for (let c = 0; c < 3; c++) sum += Math.abs(a.data[i + c] - b.data[i + c]);
  }
  return sum / ((3 * a.data.length) / 4);
}

/** Reads model.glb's JSON chunk (for asset.extras.radiosity) from the server. */
export async function fetchGltfJson(url) {
  const bytes = new Uint8Array(await (await fetch(new URL('model.glb', url))).arrayBuffer());
  const view = new DataView(bytes.buffer);
  const length = view.getUint32(12, true);
  return JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + length)));
}
