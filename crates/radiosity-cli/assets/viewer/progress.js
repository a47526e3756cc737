// The live progressive solve (only under `radiosity view --solver progressive`): ./events
// pushes one SSE `frame` per update; the page then fetches ./radiance.bin (the latest frame's
// radiance, little-endian f32 RGB per vertex in the global vertex order) and hands it on.
// A static export has no ./events: the page then just shows the model file.
export function watchProgress({ vertexCount, onFrame, onRadiance, onEnd }) {
  const state = {
    frames: [], shots: null, residual: null, converged: false, live: false,
    radianceFrame: null, // the frame whose radiance is on screen (null: the model file's)
  };
  let source = null;
  let fetching = false;
  let wanted = -1; // the newest frame announced
  let shown = -1;  // the newest frame whose radiance is on screen

  const record = (f) => {
    if (state.frames.length && state.frames[state.frames.length - 1].frame >= f.frame) return;
    state.frames.push({ frame: f.frame, shots: f.shots, residual: f.residual });
    state.shots = f.shots;
    state.residual = f.residual;
  };

  // One fetch at a time; frames announced meanwhile collapse into the next fetch (the server
  // answers with its latest frame anyway).
  const fetchRadiance = async () => {
    if (fetching || wanted <= shown) return;
    fetching = true;
    const asked = wanted;
    try {
      const response = await fetch(`./radiance.bin?frame=${asked}`, { cache: 'no-store' });
      if (!response.ok) throw new Error(`./radiance.bin: HTTP ${response.status}`);
      const bytes = await response.arrayBuffer();
      if (bytes.byteLength !== 12 * vertexCount) {
        throw new Error(`./radiance.bin has ${bytes.byteLength} bytes, the model ${vertexCount} vertices`);
      }
      // The server answers with its latest frame, at least the one asked for; a frame
      // announced while this one was in flight is fetched next.
      const frame = Number(response.headers.get('X-Radiosity-Frame') ?? asked);
      // Float32Array reads the platform's byte order; every browser platform is little-endian,
      // as the file is, but say so if that ever changes rather than show garbage.
      if (new Uint8Array(new Uint16Array([1]).buffer)[0] !== 1) throw new Error('big-endian platform');
      shown = Math.max(frame, asked); // never ask again for what was asked (no retry loop)
      state.radianceFrame = frame;
      onRadiance(new Float32Array(bytes), frame);
    } catch (e) {
      console.warn('radiosity view: live radiance:', e);
      shown = asked; // do not retry the same frame in a loop
    } finally {
      fetching = false;
    }
    if (wanted > shown) fetchRadiance();
  };

  const start = async () => {
    // The history, for a page opened after the solve started; absent on a static export.
    try {
      const r = await fetch('./progress.json', { cache: 'no-store' });
      if (r.ok) {
        const history = await r.json();
        (history.frames ?? []).forEach(record);
        state.converged = Boolean(history.converged);
        state.live = true;
        onFrame(state);
      }
    } catch { /* no server behind the page: nothing to watch */ }
    source = new EventSource('./events');
    source.addEventListener('open', () => { state.live = true; });
    source.addEventListener('frame', (event) => {
      const f = JSON.parse(event.data);
      record(f);
      state.converged = Boolean(f.converged);
      state.live = true;
      onFrame(state);
      wanted = Math.max(wanted, f.frame);
      fetchRadiance();
      if (state.converged) { source.close(); onEnd?.(state); }
    });
    // A 404 (static export), a server that stopped or a dropped connection: EventSource would
    // reconnect for ever; the contract says not to, so the page keeps what it has.
    source.addEventListener('error', () => { source.close(); onEnd?.(state); });
  };
  start();
  return state;
}
