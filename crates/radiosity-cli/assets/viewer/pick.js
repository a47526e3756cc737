// A click on a surface shows its name, material, area and radiosity (extras.radiosity.surfaces
// through the `_SURFACE` attribute), and the radiosity at the clicked point itself. Without
// `_SURFACE` (older exports) only the material (the primitive's) and the point are known.
import { Raycaster, Vector2 } from 'three';
import { formatNumber } from './colourbar.js';

const rgb = (v) => `${v.map(formatNumber).join(', ')} W/m²`;

export function setupPicking({ element, camera, model, mix, isWalking }) {
  const raycaster = new Raycaster();
  const fields = ['name', 'material', 'area', 'radiosity', 'point']
    .map((f) => [f, document.getElementById(`pick-${f}`)]);
  const field = Object.fromEntries(fields);
  let down = null;
  element.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
  element.addEventListener('pointerup', (e) => {
    // A drag orbits the camera; only a click (little movement) picks.
    if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4 || isWalking()) return;
    const rect = element.getBoundingClientRect();
    const ndc = new Vector2(((e.clientX - rect.left) / rect.width) * 2 - 1,
      -((e.clientY - rect.top) / rect.height) * 2 + 1);
    show(pick(ndc));
  });

  function pick(ndc) {
    raycaster.setFromCamera(ndc, camera);
    const hit = raycaster.intersectObjects(model.meshes.map((m) => m.mesh), false)[0];
    if (!hit) return null;
    const range = model.meshes.find((m) => m.mesh === hit.object);
    const vertices = [hit.face.a, hit.face.b, hit.face.c].map((i) => range.offset + i);
    const bary = hit.barycoord ? hit.barycoord.toArray() : [1 / 3, 1 / 3, 1 / 3];
    const point = [0, 1, 2].map((c) => Math.PI * vertices.reduce(
      (s, v, j) => s + bary[j] * model.radiance[3 * v + c], 0));
    const result = { point, material: range.mesh.userData.gltfMaterial ?? '?', surface: null };
    if (model.surfaceIndex && model.surfaces) {
      const index = Math.round(model.surfaceIndex[vertices[0]]);
      const s = model.surfaces[index];
      if (s) result.surface = { index, ...s, radiosity: surfaceRadiosity(s, model, mix) };
    }
    return result;
  }

  function show(result) {
    document.getElementById('info').hidden = false;
    if (!result) {
      fields.forEach(([, el]) => { el.textContent = '–'; });
      field.name.textContent = '(nothing under the pointer)';
      return;
    }
    const s = result.surface;
    field.name.textContent = s ? s.name : '(this export has no surface names)';
    field.name.dataset.index = s ? String(s.index) : '';
    field.material.textContent = s ? s.material : result.material;
    field.area.textContent = s ? `${formatNumber(s.area_m2)} m²` : '–';
    field.radiosity.textContent = s ? `${rgb(s.radiosity)} (surface average)` : '–';
    field.radiosity.dataset.value = s ? JSON.stringify(s.radiosity) : '';
    field.point.textContent = rgb(result.point);
    field.point.dataset.value = JSON.stringify(result.point);
  }

  return { pick, show };
}

/**
 * A surface's radiosity under the current mix: Σ_g w_g c_g ⊙ B_g from the per-group averages
 * when the export has several groups, else the total scaled by the one group's dimmer/colour.
 */
export function surfaceRadiosity(surface, model, mix) {
  const perGroup = model.groups.length > 1 ? surface.group_radiosity_w_m2 : [surface.radiosity_w_m2];
  if (!perGroup || perGroup.length !== model.groups.length) return surface.radiosity_w_m2;
  return [0, 1, 2].map((c) => perGroup.reduce(
    (sum, b, k) => sum + mix.weights[k] * mix.colours[k][c] * b[c], 0));
}
