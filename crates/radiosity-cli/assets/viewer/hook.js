// window.radiosityViewer: the test hook of the viewer contract (/work/viewer-contract.md,
// "Test hook"). Browser tests drive the page through it and read pixels back.
export function installHook(api, ready) {
  window.radiosityViewer = {
    ready,
    setExposure: api.setExposure,
    setFalseColour: api.setFalseColour,
    setGroupWeight: api.setGroupWeight,
    setGroupColour: api.setGroupColour,
    setView: api.setView,
    groups: api.groups,
    readPixels: api.readPixels,
    // progress() also says radianceFrame, the frame whose radiance is drawn (beyond the contract).
    progress: api.progress,
    // Beyond the contract, for tests of the colour bar: the false colour scale in W/m².
    falseColourScale: api.falseColourScale,
  };
}

/**
 * Renders one frame and reads the drawing buffer back in the same task (so it works whatever
 * preserveDrawingBuffer says): RGBA8, rows flipped to top row first.
 */
export function readFramebuffer(renderer, draw) {
  draw();
  const gl = renderer.getContext();
  const width = gl.drawingBufferWidth;
  const height = gl.drawingBufferHeight;
  const raw = new Uint8Array(width * height * 4);
  gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, raw);
  const data = new Uint8Array(raw.length);
  const row = width * 4;
  for (let y = 0; y < height; y++) data.set(raw.subarray((height - 1 - y) * row, (height - y) * row), y * row);
  return { width, height, data };
}
