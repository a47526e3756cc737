#!/usr/bin/env python3
"""Writes the hierarchical solver's test rooms (no dependencies beyond Python 3):

- scenes/panel-room.json: a 12 x 8 x 3 m room lit by 32 small down-facing panels hanging 2 cm
  below the ceiling, with a table, a partition and a cabinet in it; each row of eight panels
  is a light group;
- scenes/curved-room.json: an 8 x 6 x 3 m room with a tessellated sphere, pillar and torus,
  lit by six panels hanging 2 cm below the ceiling;
- crates/radiosity/tests/data/panel_room_doubled.json: the panel room with every furniture
  polygon given twice (coincident duplicates, as real models carry).

Run from the repository root: python3 scenes/make-test-rooms.py
"""

import json
import math
import os

WHITE = {"reflectance": [0.75, 0.75, 0.72]}
FLOOR = {"reflectance": [0.45, 0.4, 0.35]}
CEILING = {"reflectance": [0.8, 0.8, 0.8]}


def quad(name, material, a, b, c, d, two_sided=False):
    s = {"name": name, "material": material, "polygon": [list(map(r6, p)) for p in (a, b, c, d)]}
    if two_sided:
        s["two_sided"] = True
    return s


def poly(name, material, points):
    return {"name": name, "material": material, "polygon": [list(map(r6, p)) for p in points]}


def r6(x):
    return round(x, 6)


def room(w, d, h, wall="white"):
    """Inward-facing floor (y = 0), ceiling (y = h) and four walls of [0, w] x [0, h] x [0, d]."""
    return [
        quad("floor", "floor", (0, 0, 0), (0, 0, d), (w, 0, d), (w, 0, 0)),
        quad("ceiling", "ceiling", (0, h, 0), (w, h, 0), (w, h, d), (0, h, d)),
        quad("wall_z0", wall, (0, 0, 0), (w, 0, 0), (w, h, 0), (0, h, 0)),
        quad("wall_zd", wall, (0, 0, d), (0, h, d), (w, h, d), (w, 0, d)),
        quad("wall_x0", wall, (0, 0, 0), (0, h, 0), (0, h, d), (0, 0, d)),
        quad("wall_xw", wall, (w, 0, 0), (w, 0, d), (w, h, d), (w, h, 0)),
    ]


def box(name, material, lo, hi, bottom=True, top=True):
    """Outward-facing faces of an axis-aligned box."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    faces = [
        quad(f"{name}_top", material, (x0, y1, z0), (x0, y1, z1), (x1, y1, z1), (x1, y1, z0)),
    ] if top else []
    faces += [
        quad(f"{name}_xm", material, (x0, y0, z0), (x0, y0, z1), (x0, y1, z1), (x0, y1, z0)),
        quad(f"{name}_xp", material, (x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)),
        quad(f"{name}_zm", material, (x0, y0, z0), (x0, y1, z0), (x1, y1, z0), (x1, y0, z0)),
        quad(f"{name}_zp", material, (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)),
    ]
    if bottom:
        faces.append(
            quad(f"{name}_bottom", material, (x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1))
        )
    return faces


def panel(name, cx, cz, y, half):
    """A down-facing emitter square at height y."""
    return quad(
        name,
        "panel",
        (cx - half, y, cz - half),
        (cx + half, y, cz - half),
        (cx + half, y, cz + half),
        (cx - half, y, cz + half),
    )


def table(name, x0, z0, x1, z1, top=0.75, thick=0.04, leg=0.06):
    faces = box(f"{name}_top", "wood", (x0, top - thick, z0), (x1, top, z1))
    for k, (lx, lz) in enumerate([(x0, z0), (x1 - leg, z0), (x0, z1 - leg), (x1 - leg, z1 - leg)]):
        faces += box(f"{name}_leg{k}", "wood", (lx, 0, lz), (lx + leg, top - thick, lz + leg), bottom=False, top=False)
    return faces


def panel_room():
    w, d, h = 12.0, 8.0, 3.0
    surfaces = room(w, d, h)
    # 8 x 4 panels of 0.5 m, 2 cm below the ceiling.
    k = 0
    for i in range(8):
        for j in range(4):
            lamp = panel(f"panel_{k}", 0.75 + 1.5 * i, 1.0 + 2.0 * j, h - 0.02, 0.25)
            # Each row of panels (along x) is a light group, dimmed together in the viewer.
            lamp["group"] = f"row {j + 1}"
            surfaces.append(lamp)
            k += 1
    furniture = []
    furniture += table("table", 2.0, 2.5, 4.4, 3.7)
    # A partition 10 cm thick, 2.1 m high, from the z = 0 wall to z = 4.5 at x = 7.
    furniture += box("partition", "partition", (6.95, 0.0, 0.0), (7.05, 2.1, 4.5), bottom=False)
    # A cabinet against the far wall.
    furniture += box("cabinet", "wood", (9.0, 0.0, 7.4), (11.0, 1.8, 8.0), bottom=False)
    return {
        "units": "m",
        "materials": {
            "white": WHITE,
            "floor": FLOOR,
            "ceiling": CEILING,
            "wood": {"reflectance": [0.55, 0.4, 0.25]},
            "partition": {"reflectance": [0.3, 0.45, 0.6]},
            "panel": {"reflectance": 0.0, "emission": 60.0},
        },
        "surfaces": surfaces + furniture,
        "cameras": {"default": {"eye": [0.4, 1.7, 0.4], "target": [8.0, 1.0, 6.0], "fov_y": 60}},
    }, len(surfaces)


def sphere(name, material, centre, radius, n_lon=24, n_lat=12):
    cx, cy, cz = centre
    faces = []

    def p(i, j):
        theta = math.pi * j / n_lat  # from the top
        phi = 2 * math.pi * i / n_lon
        return (
            cx + radius * math.sin(theta) * math.cos(phi),
            cy + radius * math.cos(theta),
            cz + radius * math.sin(theta) * math.sin(phi),
        )

    for j in range(n_lat):
        for i in range(n_lon):
            a, b, c, d = p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)
            # Outward: counter-clockwise seen from outside.
            if j == 0:
                faces.append(poly(f"{name}_{j}_{i}", material, [a, c, d]))
            elif j == n_lat - 1:
                faces.append(poly(f"{name}_{j}_{i}", material, [a, b, c]))
            else:
                faces.append(poly(f"{name}_{j}_{i}", material, [a, b, c, d]))
    return faces


def fix_winding(face, centre):
    """Reverses a polygon whose Newell normal points towards `centre`."""
    pts = face["polygon"]
    n = [0.0, 0.0, 0.0]
    for k in range(len(pts)):
        x0, y0, z0 = pts[k]
        x1, y1, z1 = pts[(k + 1) % len(pts)]
        n[0] += (y0 - y1) * (z0 + z1)
        n[1] += (z0 - z1) * (x0 + x1)
        n[2] += (x0 - x1) * (y0 + y1)
    m = [sum(p[c] for p in pts) / len(pts) for c in range(3)]
    out = sum(n[c] * (m[c] - centre[c]) for c in range(3))
    if out < 0:
        face["polygon"] = pts[::-1]
    return face


def face_towards(face, point):
    """Winds a polygon so that its front faces `point`."""
    face = fix_winding(face, point)
    face["polygon"] = face["polygon"][::-1]
    return face


def pillar(name, material, cx, cz, radius, height, segments=32):
    faces = []
    for i in range(segments):
        a0 = 2 * math.pi * i / segments
        a1 = 2 * math.pi * (i + 1) / segments
        p0 = (cx + radius * math.cos(a0), cz + radius * math.sin(a0))
        p1 = (cx + radius * math.cos(a1), cz + radius * math.sin(a1))
        f = quad(
            f"{name}_{i}", material, (p0[0], 0, p0[1]), (p1[0], 0, p1[1]), (p1[0], height, p1[1]), (p0[0], height, p0[1])
        )
        faces.append(fix_winding(f, (cx, height / 2, cz)))
    return faces


def torus(name, material, centre, big, small, n_u=32, n_v=12):
    cx, cy, cz = centre
    faces = []

    def p(i, j):
        u = 2 * math.pi * i / n_u
        v = 2 * math.pi * j / n_v
        rr = big + small * math.cos(v)
        return (cx + rr * math.cos(u), cy + small * math.sin(v), cz + rr * math.sin(u))

    for i in range(n_u):
        for j in range(n_v):
            f = poly(f"{name}_{i}_{j}", material, [p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)])
            # Outward from the tube's centre line at this piece.
            u = 2 * math.pi * (i + 0.5) / n_u
            tube = (cx + big * math.cos(u), cy, cz + big * math.sin(u))
            faces.append(fix_winding(f, tube))
    return faces


def curved_room():
    w, d, h = 8.0, 6.0, 3.0
    surfaces = room(w, d, h)
    k = 0
    for i in range(3):
        for j in range(2):
            surfaces.append(panel(f"panel_{k}", 1.5 + 2.5 * i, 1.75 + 2.5 * j, h - 0.02, 0.3))
            k += 1
    objects = []
    objects += [fix_winding(f, (2.0, 1.0, 3.0)) for f in sphere("sphere", "red", (2.0, 1.0, 3.0), 0.6)]
    objects += pillar("pillar", "white", 4.5, 2.0, 0.3, h)
    objects += torus("torus", "green", (6.0, 1.2, 3.8), 0.6, 0.2)
    return {
        "units": "m",
        "materials": {
            "white": WHITE,
            "floor": FLOOR,
            "ceiling": CEILING,
            "red": {"reflectance": [0.7, 0.2, 0.15]},
            "green": {"reflectance": [0.2, 0.6, 0.25]},
            "panel": {"reflectance": 0.0, "emission": 60.0},
        },
        "surfaces": surfaces + objects,
        "cameras": {"default": {"eye": [0.4, 1.7, 0.4], "target": [5.0, 1.0, 4.0], "fov_y": 60}},
    }


def l_corridor():
    """An L-shaped corridor 3 m high (two 5 m wide arms, 32 m and 30 m long outside) lit by
    57 small panels (0.3 m) 2 cm below the ceiling, with a tessellated pillar, sphere and
    torus: the kind of scene where the hierarchy's cluster links went wrong (a wall +56 %)."""
    h = 3.0
    # Floor outline, counter-clockwise seen from above (+y): x along the first arm.
    outline = [(0, 0), (32, 0), (32, 5), (5, 5), (5, 30), (0, 30)]
    floor = [(x, 0.0, z) for x, z in outline]
    surfaces = [
        face_towards(poly("floor", "floor", floor), (10.0, 1.0, 2.5)),
        face_towards(poly("ceiling", "ceiling", [(x, h, z) for x, z in outline]), (10.0, 2.0, 2.5)),
    ]
    for k in range(len(outline)):
        (x0, z0), (x1, z1) = outline[k], outline[(k + 1) % len(outline)]
        wall = quad(f"wall_{k}", "white", (x0, 0, z0), (x1, 0, z1), (x1, h, z1), (x0, h, z0))
        # Inward: towards a point inside the L next to the wall's middle.
        mx, mz = (x0 + x1) / 2, (z0 + z1) / 2
        ex, ez = x1 - x0, z1 - z0
        length = math.hypot(ex, ez)
        nx, nz = -ez / length, ex / length  # left of the edge: inside for a CCW outline
        surfaces.append(face_towards(wall, (mx + 0.1 * nx, 1.5, mz + 0.1 * nz)))
    k = 0
    for i in range(30):
        surfaces.append(panel(f"panel_{k}", 1.2 + 1.0 * i, 1.5 if i % 2 else 3.5, h - 0.02, 0.15))
        k += 1
    for j in range(27):
        surfaces.append(panel(f"panel_{k}", 1.5 if j % 2 else 3.5, 5.5 + 0.9 * j, h - 0.02, 0.15))
        k += 1
    objects = []
    objects += pillar("pillar", "white", 20.0, 2.5, 0.35, h)
    objects += [fix_winding(f, (2.5, 1.0, 15.0)) for f in sphere("sphere", "red", (2.5, 1.0, 15.0), 0.7)]
    objects += torus("torus", "green", (10.0, 1.3, 2.5), 0.7, 0.25)
    return {
        "units": "m",
        "materials": {
            "white": WHITE,
            "floor": FLOOR,
            "ceiling": CEILING,
            "red": {"reflectance": [0.7, 0.2, 0.15]},
            "green": {"reflectance": [0.2, 0.6, 0.25]},
            "panel": {"reflectance": 0.0, "emission": 60.0},
        },
        "surfaces": surfaces + objects,
        "cameras": {"default": {"eye": [0.5, 1.7, 0.5], "target": [30.0, 1.2, 3.0], "fov_y": 60}},
    }


def doubled(scene, fixed):
    """Every polygon after the first `fixed` (the room and its lights) given twice."""
    out = dict(scene)
    surfaces = list(scene["surfaces"][:fixed])
    for s in scene["surfaces"][fixed:]:
        surfaces.append(s)
        twin = dict(s)
        twin["name"] = s["name"] + "_twin"
        surfaces.append(twin)
    out["surfaces"] = surfaces
    return out


def lamp_pairs_room():
    """The panel room with each panel replaced by two 15 cm panels 5 cm apart: each pair is
    smaller than an element, so the hierarchy keeps it as one cluster."""
    scene, _ = panel_room()
    surfaces = [s for s in scene["surfaces"] if not s["name"].startswith("panel")]
    k = 0
    for i in range(8):
        for j in range(4):
            for dx in (-0.1, 0.1):
                surfaces.append(panel(f"panel_{k}", 0.75 + 1.5 * i + dx, 1.0 + 2.0 * j, 2.98, 0.075))
                k += 1
    scene["surfaces"] = surfaces
    # The same power as the 0.5 m panels.
    scene["materials"]["panel"] = {"reflectance": 0.0, "emission": 60.0 * 0.25 / (2 * 0.15 * 0.15)}
    return scene


def shelf(name, x0, z0, x1, z1, y0, gap, thick=0.02):
    """Two boards `gap` apart: light bounces between their facing sides."""
    return box(f"{name}_low", "white", (x0, y0, z0), (x1, y0 + thick, z1)) + box(
        f"{name}_high", "white", (x0, y0 + thick + gap, z0), (x1, y0 + 2 * thick + gap, z1)
    )


def write(path, scene):
    with open(path, "w") as f:
        json.dump(scene, f, indent=1)
        f.write("\n")
    print(path, len(scene["surfaces"]), "surfaces")


if __name__ == "__main__":
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    panels, fixed = panel_room()
    write(os.path.join(root, "scenes", "panel-room.json"), panels)
    write(os.path.join(root, "scenes", "curved-room.json"), curved_room())
    write(os.path.join(root, "scenes", "l-corridor.json"), l_corridor())
    write(
        os.path.join(root, "crates", "radiosity", "tests", "data", "panel_room_doubled.json"),
        doubled(panels, fixed),
    )
    write(os.path.join(root, "crates", "radiosity", "tests", "data", "lamp_pairs_room.json"), lamp_pairs_room())
    # The doubled room with a shelf of two boards 3 cm apart, doubled too: between the boards
    # every copy gathers from both copies of the other board, Σ_j F_ij ≈ 1.8, and with
    # ρ = 0.75 each bounce between them gains power.
    shelved = doubled(panels, fixed)
    extra = doubled({"surfaces": shelf("shelf", 8.0, 1.0, 9.2, 1.5, 1.0, 0.03)}, 0)["surfaces"]
    shelved["surfaces"] = shelved["surfaces"] + extra
    write(os.path.join(root, "crates", "radiosity", "tests", "data", "doubled_shelf_room.json"), shelved)
