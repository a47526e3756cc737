// The viewer page's main module: loads ./model.glb, shows the solved radiance (tonemap.js),
// and wires the panels (groups, cameras, walk, wireframe, pick, live progress) and the test hook.
import {
  WebGLRenderer, Scene, PerspectiveCamera, Color, Vector3, LineSegments, LineBasicMaterial,
  WireframeGeometry, NoToneMapping, LinearSRGBColorSpace, Timer, Raycaster,
} from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { loadModel } from './model.js';
import { mixGroups, falseColourScale } from './mix.js';
import { drawColourBar, formatNumber } from './colourbar.js';
import { buildGroupsPanel } from './groups.js';
import { Walk } from './walk.js';
import { setupPicking } from './pick.js';
import { watchProgress } from './progress.js';
import { drawConvergence } from './plot.js';
import { installHook, readFramebuffer } from './hook.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);

// preserveDrawingBuffer so that screenshots and readPixels see the last frame. Antialiasing
// blends sRGB-encoded samples at edges; ?antialias=0 turns it off (the tests' pixel arithmetic
// wants every pixel to be one fragment's tone-mapped value).
const renderer = new WebGLRenderer({ antialias: params.get('antialias') !== '0', preserveDrawingBuffer: true });
// The shader writes display values itself: three must not tone map or convert them again.
renderer.toneMapping = NoToneMapping;
renderer.outputColorSpace = LinearSRGBColorSpace;
renderer.setPixelRatio(window.devicePixelRatio);
renderer.setSize(innerWidth, innerHeight);
$('view').append(renderer.domElement);

const scene = new Scene();
scene.background = new Color(0x000000);
const camera = new PerspectiveCamera(50, innerWidth / innerHeight, 0.01, 1000);
const orbit = new OrbitControls(camera, renderer.domElement);
orbit.enableDamping = false; // a view set by the test hook must stay put

let resolveReady;
let rejectReady;
const ready = new Promise((resolve, reject) => { resolveReady = resolve; rejectReady = reject; });
const t0 = performance.now();

async function main() {
  const model = await loadModel('./model.glb');
  scene.add(model.scene);
  document.title = `${model.name} – radiosity view`;
  $('title').textContent = model.name;

  const mix = { weights: model.groups.map(() => 1), colours: model.groups.map(() => [1, 1, 1]) };
  const view = { exposure: model.extras?.exposure ?? 0, falseColour: false, scale: null };
  let live = false; // a live solve's frame replaced the file's groups

  const remix = () => {
    mixGroups(model.radiance, model.groups, mix.weights, mix.colours);
    model.meshes.forEach((m) => { m.attribute.needsUpdate = true; });
    view.scale = falseColourScale(model.radiance);
    model.material.uniforms.log10Min.value = view.scale.log10Min;
    model.material.uniforms.log10Max.value = view.scale.log10Max;
    drawColourBar($('colour-bar-canvas'), $('colour-bar-labels'), $('colour-bar-title'), view.scale);
  };
  const refreshGroups = model.groups.length > 1 || model.extras?.groups
    ? buildGroupsPanel($('groups'), model.groups, mix, remix) : () => {};
  $('groups-section').hidden = !(model.groups.length > 1 || model.extras?.groups);
  remix();

  const setExposure = (stops) => {
    view.exposure = Number(stops);
    model.material.uniforms.exposureScale.value = 2 ** view.exposure;
    $('exposure').value = String(view.exposure);
    $('exposure-value').textContent = view.exposure.toFixed(1);
  };
  const setFalseColour = (on) => {
    view.falseColour = Boolean(on);
    model.material.uniforms.falseColour.value = view.falseColour;
    $('false-colour').checked = view.falseColour;
    $('colour-bar').hidden = !view.falseColour;
  };
  setExposure(view.exposure);
  $('exposure').addEventListener('input', (e) => setExposure(e.target.value));
  $('false-colour').addEventListener('change', (e) => setFalseColour(e.target.checked));

  // Wireframe: the mesh's triangles drawn over the surfaces (built on first use: a big model's
  // edge list is large). Elements that are quads show as two triangles.
  let wire = null;
  $('wireframe').addEventListener('change', (e) => {
    if (!wire) {
      wire = model.meshes.map(({ mesh }) => {
        const lines = new LineSegments(new WireframeGeometry(mesh.geometry),
          new LineBasicMaterial({ color: 0x40ff40, transparent: true, opacity: 0.35, depthTest: true }));
        lines.matrixAutoUpdate = false;
        lines.matrix.copy(mesh.matrixWorld);
        scene.add(lines);
        return lines;
      });
    }
    wire.forEach((l) => { l.visible = e.target.checked; });
  });

  // Cameras: "initial" frames the whole model; then the scene's own cameras.
  const size = model.box.getSize(new Vector3()).length();
  camera.near = size / 2000;
  camera.far = size * 20;
  const cameras = [{ name: 'initial (whole model, orbit)', fit: true },
    ...(model.extras?.cameras ?? [])];
  const setView = ({ eye, target, up = [0, 1, 0], fov = null }) => {
    if (walk.active) walk.stop();
    camera.position.fromArray(eye);
    camera.up.fromArray(up);
    if (fov) camera.fov = fov;
    camera.updateProjectionMatrix();
    orbit.target.fromArray(target);
    orbit.update();
  };
  const useCamera = (k) => {
    const c = cameras[k];
    if (c.fit) {
      const centre = model.box.getCenter(new Vector3());
      const d = (0.5 * size) / Math.tan((Math.PI / 180) * 25);
      setView({ eye: [centre.x + 0.3 * d, centre.y + 0.4 * d, centre.z + 0.85 * d],
        target: centre.toArray(), fov: 50 });
    } else {
      setView({ eye: c.eye, target: c.target, up: c.up, fov: c.fov_y_degrees });
    }
  };
  cameras.forEach((c, k) => $('cameras').append(new Option(c.name, String(k))));
  $('cameras').addEventListener('change', (e) => useCamera(Number(e.target.value)));

  // The floor under the walker: the first surface below, searched from the eye's height
  // (a little above, so the floor just walked on is found again).
  const down = new Raycaster();
  const floorBelow = (p) => {
    down.set(new Vector3(p.x, p.y + 0.1, p.z), new Vector3(0, -1, 0));
    const hit = down.intersectObjects(model.meshes.map((m) => m.mesh), false)[0];
    return hit ? hit.point.y : model.box.min.y;
  };
  const walk = new Walk(camera, renderer.domElement, floorBelow);
  // The default eye height is a person's, unless the model is smaller than a person (a
  // Cornell box): then 60 % of its height.
  walk.eyeHeight = Math.min(1.6, 0.6 * (model.box.max.y - model.box.min.y));
  $('eye-height').value = walk.eyeHeight.toFixed(2);
  $('walk').addEventListener('click', () => walk.start());
  $('walk-speed').addEventListener('input', (e) => { walk.speed = Number(e.target.value) || walk.speed; });
  $('eye-height').addEventListener('input', (e) => { walk.eyeHeight = Number(e.target.value) || walk.eyeHeight; });
  walk.controls.addEventListener('lock', () => { orbit.enabled = false; });
  walk.controls.addEventListener('unlock', () => {
    // Back to orbiting around a point ahead of where the walk ended.
    orbit.target.copy(camera.getWorldDirection(new Vector3()).multiplyScalar(0.1 * size).add(camera.position));
    orbit.enabled = true;
    orbit.update();
  });
  useCamera(cameras.length > 1 ? 1 : 0); // a scene camera first: the render's view
  $('cameras').value = cameras.length > 1 ? '1' : '0';

  setupPicking({ element: renderer.domElement, camera, model, mix, isWalking: () => walk.active });

  const progress = watchProgress({
    vertexCount: model.vertexCount,
    onFrame: (state) => {
      $('progress-section').hidden = false;
      $('shots').textContent = state.shots ?? '–';
      $('residual').textContent = state.residual == null ? '–' : state.residual.toExponential(2);
      $('converged').textContent = state.converged ? '(converged)' : '(solving…)';
      drawConvergence($('plot'), state.frames);
    },
    onRadiance: (radiance) => {
      // A live frame is the total of all groups: the file's per-group split no longer
      // applies, so it becomes the one group (the dimmer still scales it).
      if (!live) {
        live = true;
        model.groups = [{ name: 'live solve (all lights)', attribute: null, emitters: [], data: radiance }];
        mix.weights = [1];
        mix.colours = [[1, 1, 1]];
        $('groups-section').hidden = true;
      }
      model.groups[0].data = radiance;
      remix();
    },
  });

  // Render continuously (the walk and the FPS readout need it); the HUD updates twice a second.
  const timer = new Timer();
  let frames = 0;
  let fpsSince = performance.now();
  let fps = 0;
  const draw = () => renderer.render(scene, camera);
  const hud = () => {
    const p = camera.position;
    $('hud').textContent = [
      `${model.name}: ${model.vertexCount} vertices, ${model.triangleCount} triangles`
        + (model.extras?.elements ? `, ${model.extras.elements} elements` : '')
        + (model.extras?.solver ? `, ${model.extras.solver}` : ''),
      `exposure ${view.exposure.toFixed(1)} stops, ${view.falseColour ? 'false colour (log W/m²)' : 'sRGB (as the PNG)'}`,
      `${walk.active ? `walking ${walk.speed} m/s, eye ${walk.eyeHeight.toFixed(2)} m` : 'orbit'}; `
        + `camera at (${p.x.toFixed(2)}, ${p.y.toFixed(2)}, ${p.z.toFixed(2)}) m; model ${size.toFixed(2)} m across`,
      `${fps.toFixed(1)} frames/s` + (progress.shots != null ? `; shots ${progress.shots}, residual ${progress.residual?.toExponential(2)}` : ''),
    ].join('\n');
  };
  const loop = (time) => {
    timer.update(time);
    walk.update(timer.getDelta());
    draw();
    frames += 1;
    const now = performance.now();
    if (now - fpsSince > 500) {
      fps = (1000 * frames) / (now - fpsSince);
      frames = 0;
      fpsSince = now;
      hud();
    }
    requestAnimationFrame(loop);
  };
  addEventListener('resize', () => {
    camera.aspect = innerWidth / innerHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(innerWidth, innerHeight);
  });

  installHook({
    setExposure,
    setFalseColour,
    setGroupWeight: (k, w) => { mix.weights[k] = Number(w); refreshGroups(); remix(); },
    setGroupColour: (k, c) => { mix.colours[k] = [...c].map(Number); refreshGroups(); remix(); },
    setView: (v) => setView(v),
    groups: () => model.groups.map((g, k) => ({ name: g.name, attribute: g.attribute,
      emitters: g.emitters, weight: mix.weights[k], colour: mix.colours[k] })),
    readPixels: () => readFramebuffer(renderer, draw),
    progress: () => ({ frames: progress.frames.length, shots: progress.shots,
      frame: progress.frames.at(-1)?.frame ?? null, // beyond the contract: the last frame's number
      residual: progress.residual, converged: progress.converged,
      // Beyond the contract: which frame's radiance is drawn (null: the model file's).
      radianceFrame: progress.radianceFrame }),
    falseColourScale: () => ({ ...view.scale }),
  }, ready);
  draw();
  hud();
  const loadSeconds = (performance.now() - t0) / 1000;
  $('status').textContent = `loaded in ${formatNumber(loadSeconds)} s`;
  window.radiosityViewerLoadSeconds = loadSeconds;
  requestAnimationFrame(loop);
  resolveReady();
}

// The hook exists from the start so a test can await `ready` and see a failure as a rejection.
window.radiosityViewer = { ready };
main().catch((e) => {
  console.error(e);
  $('status').textContent = `could not show the model: ${e.message}`;
  rejectReady(e);
});
