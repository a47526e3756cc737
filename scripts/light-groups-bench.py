#!/usr/bin/env python3
"""Times per-group solves against separate solves (BENCHMARKS.md, "Light groups").

Writes three kinds of variant of scenes/panel-room.json into a scratch folder (the room as it
is, with its four rows of panels in four light groups; the same without "group", one group;
and each row alone, the other rows' panels not emitting), then runs the release CLI's
`solve` on each under /usr/bin/time: the first two interleaved `--rounds` times, each row once.

Run from the repository root after `cargo build --release -p radiosity-cli`:
    python3 scripts/light-groups-bench.py [--rounds 2] [--dir /tmp/groups-bench]
"""

import argparse
import copy
import json
import os
import subprocess

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--rounds", type=int, default=2)
parser.add_argument("--dir", default="/tmp/groups-bench")
args = parser.parse_args()
os.makedirs(args.dir, exist_ok=True)

room = json.load(open(os.path.join(root, "scenes", "panel-room.json")))
rows = sorted({s["group"] for s in room["surfaces"] if "group" in s})
variants = {"groups": room}
one = copy.deepcopy(room)
for s in one["surfaces"]:
    s.pop("group", None)
variants["one"] = one
for row in rows:
    alone = copy.deepcopy(room)
    alone["materials"]["dark panel"] = {"reflectance": 0.0}
    for s in alone["surfaces"]:
        group = s.pop("group", None)
        if group is not None and group != row:
            s["material"] = "dark panel"
    variants[row.replace(" ", "")] = alone
for name, scene in variants.items():
    with open(os.path.join(args.dir, f"{name}.json"), "w") as f:
        json.dump(scene, f)

binary = os.path.join(os.environ.get("CARGO_TARGET_DIR", os.path.join(root, "target")), "release", "radiosity")
runs = [name for _ in range(args.rounds) for name in ("groups", "one")]
runs += [row.replace(" ", "") for row in rows]
for name in runs:
    out = subprocess.run(
        ["/usr/bin/time", "-f", f"{name} %e s %M KB", binary, "solve", f"{name}.json", "-o", f"{name}.out.json"],
        cwd=args.dir,
        capture_output=True,
        text=True,
    )
    print(out.stderr.strip().splitlines()[-2])
    print(out.stderr.strip().splitlines()[-1], flush=True)
