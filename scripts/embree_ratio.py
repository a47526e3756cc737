#!/usr/bin/env python3
"""Our occlusion rays per second against Embree's, on the same rays, in the same run.

    python3 scripts/embree_ratio.py [--rays N] [--elements N] [--rounds R] [--repeats K]
                                    [--threads T] [--scene FILE]... [--json FILE]

1. Builds `crates/radiosity/examples/occlusion_rays.rs` in release.
2. Makes a virtual environment ($EMBREE_VENV, default target/embree-venv) with the `embreex`
   and `numpy` packages from PyPI, and re-runs itself inside it.
3. For each scene (the built-in Cornell box, scenes/living-room.json, then any --scene): runs
   the example once with --out, which writes the occluder triangles and the rays (the
   form-factor stage's rays: element point to element point, ends lifted, trimmed) and our
   blocked flag per ray; builds an Embree scene over the same f32 triangles; casts the same
   rays as occlusion queries and reports how many of them the two disagree on.
4. Times, interleaved for --rounds rounds: the example (our `segment_clear`, median of
   --repeats passes, with rayon's pool at --threads and on one thread), then Embree (median of
   --repeats passes, on one thread, and on --threads Python threads each casting a contiguous
   share of the rays: embreex's `run` releases the GIL, so they run in parallel). Prints the
   medians over the rounds and the ratios ours / Embree. Single-threaded passes are timed
   both by the wall clock and by the CPU time of their thread (Linux schedstat), which leaves
   out the time other processes held the core: on a shared machine that is the steadier one.

embreex's `run` casts each ray with `rtcOccluded1`, one after the other, from t = 0; so the
file stores the trimmed start as the origin and the trimmed length as tfar. Downloads a
package, so it is not part of the test suite.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "target" / "release" / "examples" / "occlusion_rays"
MAGIC = b"RADOCC01"


def venv_dir():
    return Path(os.environ.get("EMBREE_VENV", ROOT / "target" / "embree-venv"))


def in_venv():
    return Path(sys.prefix).resolve() == venv_dir().resolve()


def bootstrap(argv):
    """Builds the example, makes the venv, and re-runs this script inside it."""
    subprocess.run(
        ["cargo", "build", "--release", "--locked", "-p", "radiosity", "--example", "occlusion_rays"],
        cwd=ROOT,
        check=True,
    )
    venv = venv_dir()
    python = venv / "bin" / "python"
    if not python.exists():
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    probe = subprocess.run([str(python), "-c", "import embreex, numpy"], capture_output=True)
    if probe.returncode != 0:
        subprocess.run([str(python), "-m", "pip", "install", "--quiet", "embreex", "numpy"], check=True)
    os.execv(str(python), [str(python), str(Path(__file__).resolve()), *argv])


def run_example(scene, args, out=None):
    cmd = [str(args.example), "--elements", str(args.elements), "--rays", str(args.rays),
           "--repeats", str(args.repeats)]
    if scene is not None:
        cmd += ["--scene", str(scene)]
    if out is not None:
        cmd += ["--out", str(out)]
    env = dict(os.environ, RAYON_NUM_THREADS=str(args.threads))
    done = subprocess.run(cmd, cwd=ROOT, env=env, check=True, capture_output=True, text=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def thread_cpu_seconds():
    """Seconds this thread has run on a CPU (Linux schedstat), or None."""
    try:
        with open("/proc/thread-self/schedstat") as f:
            return int(f.read().split()[0]) * 1e-9
    except OSError:
        return None


def load(path):
    import numpy as np

    data = path.read_bytes()
    if data[:8] != MAGIC:
        raise SystemExit(f"{path}: not an occlusion-ray file")
    t, n = (int(x) for x in np.frombuffer(data, "<u4", 2, 8))
    tri_at, ray_at = 16, 16 + 36 * t
    flag_at = ray_at + 28 * n
    triangles = np.frombuffer(data, "<f4", 9 * t, tri_at).reshape(t, 3, 3).astype(np.float32)
    rays = np.frombuffer(data, "<f4", 7 * n, ray_at).reshape(n, 7)
    origins = np.ascontiguousarray(rays[:, 0:3], dtype=np.float32)
    directions = np.ascontiguousarray(rays[:, 3:6], dtype=np.float32)
    tfar = np.ascontiguousarray(rays[:, 6], dtype=np.float32)
    ours = np.frombuffer(data, np.uint8, n, flag_at).astype(bool)
    return triangles, origins, directions, tfar, ours


class Embree:
    def __init__(self, triangles):
        from embreex import mesh_construction, rtcore_scene

        t = time.perf_counter()
        self.scene = rtcore_scene.EmbreeScene()
        mesh_construction.TriangleMesh(self.scene, triangles)
        self.scene.run(triangles[:1, 0], triangles[:1, 1] - triangles[:1, 0], query="OCCLUDED")
        self.build_seconds = time.perf_counter() - t  # the first run commits the scene

    def blocked(self, origins, directions, tfar):
        # embreex returns 0 (a geometry id) for an occluded ray and -1 for a clear one.
        return self.scene.run(origins, directions, dists=tfar, query="OCCLUDED") != -1

    def pass_seconds(self, origins, directions, tfar, threads):
        n = len(origins)
        bounds = [n * k // threads for k in range(threads + 1)]
        chunks = [(origins[a:b], directions[a:b], tfar[a:b].copy()) for a, b in zip(bounds, bounds[1:])]
        counts = [0] * threads

        def work(k):
            counts[k] = int(self.blocked(*chunks[k]).sum())

        c = thread_cpu_seconds()
        t = time.perf_counter()
        if threads == 1:
            work(0)
        else:
            pool = [threading.Thread(target=work, args=(k,)) for k in range(threads)]
            for th in pool:
                th.start()
            for th in pool:
                th.join()
        wall = time.perf_counter() - t
        cpu = thread_cpu_seconds() if threads == 1 and c is not None else None
        return wall, (cpu - c if cpu is not None else None), sum(counts)

    def timed(self, origins, directions, tfar, threads, repeats):
        """Median wall seconds, median CPU seconds (one thread only), blocked count."""
        runs = [self.pass_seconds(origins, directions, tfar, threads) for _ in range(repeats)]
        cpu = [c for _, c, _ in runs if c is not None]
        return (statistics.median(w for w, _, _ in runs),
                statistics.median(cpu) if cpu else None, runs[-1][2])


def measure(scene, label, args):
    import numpy as np

    path = ROOT / "target" / f"occlusion-rays-{label}.bin"
    first = run_example(scene, args, out=path)
    triangles, origins, directions, tfar, ours = load(path)
    n = len(origins)
    embree = Embree(triangles)
    theirs = embree.blocked(origins, directions, tfar.copy())
    disagree = int(np.count_nonzero(theirs != ours))
    print(f"\n== {label}: {first['elements']} elements, {len(triangles)} occluder triangles, "
          f"{n} rays, embree build {embree.build_seconds * 1e3:.1f} ms")
    print(f"   blocked: ours {int(ours.sum())}, Embree {int(theirs.sum())}; "
          f"disagree on {disagree} rays ({disagree / n:.2e})")

    keys = ("ours_1", "ours_1_cpu", "ours_traverse_1_cpu", "ours_t",
            "embree_1", "embree_1_cpu", "embree_t")
    samples = {k: [] for k in keys}
    blocked = int(ours.sum())
    for r in range(args.rounds):
        o = first if r == 0 else run_example(scene, args)
        assert o["rays"] == n and o["blocked"] == blocked, "the example drew other rays"
        samples["ours_t"].append(n / o["multi_thread_seconds"])
        samples["ours_1"].append(n / o["single_thread_seconds"])
        if o.get("single_thread_cpu_seconds"):
            samples["ours_1_cpu"].append(n / o["single_thread_cpu_seconds"])
            samples["ours_traverse_1_cpu"].append(n / o["traversal_only_cpu_seconds"])
        wall, cpu, count = embree.timed(origins, directions, tfar, 1, args.repeats)
        assert count == int(theirs.sum())
        samples["embree_1"].append(n / wall)
        if cpu:
            samples["embree_1_cpu"].append(n / cpu)
        wall, _, count = embree.timed(origins, directions, tfar, args.threads, args.repeats)
        assert count == int(theirs.sum())
        samples["embree_t"].append(n / wall)
    med = {k: statistics.median(v) if v else float("nan") for k, v in samples.items()}
    ratio = {
        "single_thread_cpu": med["ours_1_cpu"] / med["embree_1_cpu"],
        "single_thread_wall": med["ours_1"] / med["embree_1"],
        "threads_wall": med["ours_t"] / med["embree_t"],
        "traversal_only_cpu": med["ours_traverse_1_cpu"] / med["embree_1_cpu"],
    }
    t = args.threads
    m = {k: v / 1e6 for k, v in med.items()}
    print(f"   Mrays/s, medians of {args.rounds} rounds x {args.repeats} passes (ours / Embree = ratio):")
    print(f"     1 thread, per CPU second: {m['ours_1_cpu']:6.2f} / {m['embree_1_cpu']:6.2f} = "
          f"{ratio['single_thread_cpu']:.2f}   (our traversal alone {m['ours_traverse_1_cpu']:.2f}, "
          f"{ratio['traversal_only_cpu']:.2f})")
    print(f"     1 thread, wall clock    : {m['ours_1']:6.2f} / {m['embree_1']:6.2f} = "
          f"{ratio['single_thread_wall']:.2f}")
    print(f"     {t} threads, wall clock   : {m['ours_t']:6.2f} / {m['embree_t']:6.2f} = "
          f"{ratio['threads_wall']:.2f}")
    per_round = [a / b for a, b in zip(samples["ours_1_cpu"], samples["embree_1_cpu"])]
    print("     1-thread CPU ratio per round: " + " ".join(f"{x:.2f}" for x in per_round))
    return {
        "scene": label,
        "elements": first["elements"],
        "occluder_triangles": len(triangles),
        "rays": n,
        "blocked_ours": int(ours.sum()),
        "blocked_embree": int(theirs.sum()),
        "disagreeing_rays": disagree,
        "threads": t,
        "rays_per_second": med,
        "ratio": ratio,
        "samples": samples,
    }


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rays", type=int, default=2_000_000)
    p.add_argument("--elements", type=int, default=4000)
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    p.add_argument("--scene", type=Path, action="append", default=[],
                   help="another scene file (repeatable)")
    p.add_argument("--no-default-scenes", action="store_true",
                   help="only the --scene files")
    p.add_argument("--json", type=Path, help="also write the figures here")
    p.add_argument("--example", type=Path, default=EXAMPLE,
                   help="an occlusion_rays binary to time instead of this tree's (e.g. an older "
                        "build kept for comparison)")
    args = p.parse_args(argv)
    if not in_venv():
        bootstrap(argv)
    scenes = [] if args.no_default_scenes else [(None, "cornell"), (ROOT / "scenes" / "living-room.json", "living-room")]
    scenes += [(s.resolve(), s.stem) for s in args.scene]
    results = [measure(scene, label, args) for scene, label in scenes]
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main(sys.argv[1:])
