// Loads ./model.glb as `radiosity export` writes it and gathers what the page needs, in the
// file's global vertex order (primitive k's vertices after primitive k−1's: the order
// ./radiance.bin uses). Works with today's exports (only `_RADIANCE`, no extras.radiosity)
// and with the contract's additions (`_SURFACE`, one attribute per light group).
import { Box3, BufferAttribute } from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { createRadianceMaterial } from './tonemap.js';

// three's GLTFLoader lowercases custom attribute names: `_RADIANCE` arrives as `_radiance`.
const threeName = (gltfName) => gltfName.toLowerCase();

export async function loadModel(url) {
  const gltf = await new GLTFLoader().loadAsync(url);
  const json = gltf.parser.json;
  const extras = json.asset?.extras?.radiosity ?? null;
  const meshes = [];
  gltf.scene.traverse((o) => { if (o.isMesh) meshes.push(o); });
  const primitives = (json.meshes ?? []).reduce((n, m) => n + m.primitives.length, 0);
  if (meshes.length !== primitives) {
    // Without one three mesh per primitive the global vertex order cannot be rebuilt.
    throw new Error(`model.glb: ${primitives} primitives but three made ${meshes.length} meshes`);
  }
  const vertexCount = meshes.reduce((n, m) => n + m.geometry.attributes.position.count, 0);

  // Groups as declared, or `_RADIANCE` as the one group of today's exports.
  const declared = extras?.groups?.length ? extras.groups
    : [{ name: 'all lights', attribute: '_RADIANCE', emitters: [], power_w: null }];
  const groups = declared.map((g) => ({
    name: g.name,
    attribute: g.attribute,
    emitters: g.emitters ?? [],
    powerW: g.power_w ?? null,
    data: gather(meshes, threeName(g.attribute), 3, vertexCount),
  }));
  const surfaceIndex = meshes.every((m) => m.geometry.attributes._surface)
    ? gather(meshes, '_surface', 1, vertexCount) : null;

  // One mixed radiance array for the whole model; each mesh's attribute is a view into it,
  // so one mix updates every primitive.
  const radiance = new Float32Array(3 * vertexCount);
  const material = createRadianceMaterial();
  const ranges = [];
  let offset = 0;
  for (const mesh of meshes) {
    const count = mesh.geometry.attributes.position.count;
    const attribute = new BufferAttribute(radiance.subarray(3 * offset, 3 * (offset + count)), 3);
    mesh.geometry.setAttribute('radiance', attribute);
    // The loader's PBR material (with COLOR_0 as a multiplier under lights) is not shown.
    mesh.userData.gltfMaterial = mesh.material.name;
    mesh.material = material;
    ranges.push({ mesh, offset, count, attribute });
    offset += count;
  }
  return {
    scene: gltf.scene,
    name: extras?.scene ?? json.asset?.extras?.scene ?? json.scenes?.[0]?.name ?? 'model',
    extras,
    meshes: ranges,
    material,
    vertexCount,
    triangleCount: meshes.reduce((n, m) => n + m.geometry.index.count / 3, 0),
    groups,
    surfaces: extras?.surfaces ?? null,
    surfaceIndex,
    radiance,
    box: new Box3().setFromObject(gltf.scene),
  };
}

/** Concatenates one attribute of every mesh into a global-order array. */
function gather(meshes, name, size, vertexCount) {
  const out = new Float32Array(size * vertexCount);
  let offset = 0;
  for (const mesh of meshes) {
    const attribute = mesh.geometry.attributes[name];
    if (!attribute || attribute.itemSize !== size) {
      throw new Error(`model.glb: a primitive has no ${size}-component attribute ${name}`);
    }
    for (let i = 0; i < attribute.count; i++) {
      for (let c = 0; c < size; c++) out[size * (offset + i) + c] = attribute.getComponent(i, c);
    }
    offset += attribute.count;
  }
  return out;
}
