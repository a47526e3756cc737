#!/usr/bin/env python3
"""Writes lights.gltf: a 10 m x 10 m floor (two triangles, facing +y, baseColor 0.5) lit only
by the file's own KHR_lights_punctual lights, for tests/import_gltf_lights.rs:

- a white point light of 200 cd on a node translated to (0, 2, 0);
- a spot light of 400 cd (inner 10 deg, outer 20 deg) on a node at (3, 2, 0), rotated by a
  quaternion so that its -z axis points straight down (-y);
- a directional light of 1000 lx, coloured (1, 0.5, 0.25), on a node rotated by -60 deg
  about +x, so that it shines along (0, -sin 60, -cos 60): from 60 deg above the horizon,
  lighting the floor at 1000 sin 60 lx times the colour.

Run it from this folder: python3 make-lights.py. The output is validated by the Khronos
glTF validator (node tools/gltf-validator/validate.mjs) with 0 errors.
"""
import base64, json, math, struct

positions = [(-5, 0, -5), (-5, 0, 5), (5, 0, 5), (5, 0, -5)]
indices = [0, 1, 2, 0, 2, 3]
blob = b"".join(struct.pack("<3f", *p) for p in positions) + struct.pack("<6H", *indices)
blob += b"\0" * (-len(blob) % 4)

def quat_axis_angle(axis, angle):
    s = math.sin(angle / 2)
    return [axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2)]

# -z rotated about +x by -90 deg points to -y.
down = quat_axis_angle((1, 0, 0), -math.pi / 2)
# -z rotated about +x by -60 deg points to (0, -sin 60, -cos 60).
sun = quat_axis_angle((1, 0, 0), -math.radians(60))

doc = {
    "asset": {"version": "2.0", "generator": "radiosity tests/data/gltf/make-lights.py"},
    "extensionsUsed": ["KHR_lights_punctual"],
    "extensions": {"KHR_lights_punctual": {"lights": [
        {"name": "bulb", "type": "point", "intensity": 200.0, "color": [1, 1, 1]},
        {"name": "spot", "type": "spot", "intensity": 400.0,
         "spot": {"innerConeAngle": math.radians(10), "outerConeAngle": math.radians(20)}},
        {"name": "sun", "type": "directional", "intensity": 1000.0, "color": [1, 0.5, 0.25]},
    ]}},
    "scene": 0,
    "scenes": [{"nodes": [0, 1, 2, 3]}],
    "nodes": [
        {"name": "floor", "mesh": 0},
        {"name": "bulb node", "translation": [0, 2, 0],
         "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"name": "spot node", "translation": [3, 2, 0], "rotation": down,
         "extensions": {"KHR_lights_punctual": {"light": 1}}},
        {"name": "sun node", "rotation": sun,
         "extensions": {"KHR_lights_punctual": {"light": 2}}},
    ],
    "meshes": [{"name": "floor", "primitives": [
        {"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
    "materials": [{"name": "grey", "pbrMetallicRoughness": {
        "baseColorFactor": [0.5, 0.5, 0.5, 1], "metallicFactor": 0}}],
    "buffers": [{"byteLength": len(blob),
                 "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
    "bufferViews": [
        {"buffer": 0, "byteOffset": 0, "byteLength": 48, "target": 34962},
        {"buffer": 0, "byteOffset": 48, "byteLength": 12, "target": 34963},
    ],
    "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
         "min": [-5, 0, -5], "max": [5, 0, 5]},
        {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"},
    ],
}
with open("lights.gltf", "w") as f:
    json.dump(doc, f, indent=1)
    f.write("\n")
