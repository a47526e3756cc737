#!/usr/bin/env python3
"""Accuracy of the default solve against the path tracer, scene by scene, as a Markdown table.

    python3 scripts/accuracy-table.py [--binary PATH] [--target-error E | --samples N]
                                      [--keep DIR] [--timeout S] [--keep-going]
                                      [SCENE ...] [-- EXTRA CLI OPTIONS]

For each scene (default: every `scenes/*.json` and `crates/radiosity/tests/data/*.json` with an
emitter) runs the release CLI

    radiosity solve SCENE --check --check-target-error E --quiet -o OUT.json [EXTRA ...]

(`--check-samples N` instead with --samples N),

under `/usr/bin/time -f %M,%e` (peak resident memory, wall time), reads the solution and its
`"check"` report, and prints one row per scene: elements, the solver that ran (and whether
`--solver auto` chose the dense or the hierarchical one), solve and check seconds, peak MB, the
check's area-weighted mean |relative difference|, the worst surface among those holding at
least 0.5 % of the scene's area (name, signed relative difference, z-score), how many surfaces
are beyond 3 standard errors (all / big ones), the largest relative standard error on the big
surfaces, and whether the targets are met: area-weighted within 1.5 % and every big surface
within 3 %. "Solve s" is the run's wall time less the check's own seconds (scene loading,
meshing, form factors, refinement rounds and the solve). The check sizes each surface's sample
for a relative standard error of E (default 0.0025: the pilot's sizing leaves the big
surfaces near 0.25 %); a big surface whose standard error is above 1 % is flagged, since its
z-score says little. Build the CLI first: `cargo build --release -p radiosity-cli`.

Exits non-zero, naming the scene, the command and its standard error, when a run fails (or
runs past --timeout); with --keep-going it lists the failures under the table instead.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
BIG_SHARE = 0.005
AREA_TARGET = 0.015
SURFACE_TARGET = 0.03


@dataclass
class Row:
    scene: str
    elements: int
    solver: str
    solve_seconds: float
    check_seconds: float
    peak_mb: float
    area_weighted: float
    worst_name: str
    worst_difference: float | None
    worst_z: float | None
    beyond_all: int
    beyond_big: int
    big_surfaces: int
    largest_big_error: float
    meets_area: bool
    meets_surfaces: bool


def emits(value: Any) -> bool:
    """Whether a material's `emission` (a number or an RGB list) is anywhere positive."""
    if isinstance(value, int | float):
        return value > 0
    if isinstance(value, list):
        return any(isinstance(v, int | float) and v > 0 for v in value)
    return False


def has_emitter(path: Path) -> bool:
    """Whether a scene file defines an emitting material (its own or a mesh's override)."""
    document = json.loads(path.read_text())
    materials: list[Any] = list(document.get("materials", {}).values())
    for mesh in document.get("meshes", []):
        materials.extend(mesh.get("materials", {}).values())
    return any(isinstance(m, dict) and emits(m.get("emission")) for m in materials)


def default_scenes() -> list[Path]:
    found = sorted((ROOT / "scenes").glob("*.json"))
    found += sorted((ROOT / "crates/radiosity/tests/data").glob("*.json"))
    return [p for p in found if has_emitter(p)]


class RunFailedError(Exception):
    """A scene's run failed: the message names the scene, the command and its stderr."""


def fail(scene: str, command: list[str], why: str) -> None:
    raise RunFailedError(f"{scene} failed: {why}\n  command: {' '.join(command)}")


def measure(
    binary: Path,
    scene: Path,
    sizing: list[str],
    out: Path,
    extra: list[str],
    timeout: float,
) -> Row:
    """Runs the solve and its check on one scene and reduces the JSON to a table row."""
    name = scene.stem
    command = [
        "/usr/bin/time",
        "-f",
        "%M,%e",
        str(binary),
        "solve",
        str(scene),
        "--check",
        *sizing,
        "--quiet",
        "-o",
        str(out),
        *extra,
    ]
    # A session of its own, so that a timeout stops the CLI too, not only /usr/bin/time.
    with subprocess.Popen(
        command,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    ) as process:
        try:
            _, stderr = process.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.communicate()
            fail(name, command, f"still running after {timeout:.0f} s (stopped)")
            raise  # unreachable: fail raises
    run = subprocess.CompletedProcess(command, process.returncode, "", stderr)
    if run.returncode != 0:
        fail(name, command, f"exit status {run.returncode}; stderr:\n{run.stderr.strip()}")
    # /usr/bin/time writes its line last on standard error.
    try:
        peak_kb, wall = (float(x) for x in run.stderr.strip().splitlines()[-1].split(","))
    except (IndexError, ValueError):
        fail(name, command, f"no `%M,%e` line from /usr/bin/time; stderr:\n{run.stderr}")
        raise
    document = json.loads(out.read_text())
    check = document["check"]
    summary = check["summary"]
    surfaces: list[dict[str, Any]] = check["surfaces"]
    total_area = sum(s["area"] for s in surfaces)
    big = [s for s in surfaces if s["area"] >= BIG_SHARE * total_area]

    def size(s: dict[str, Any]) -> float:
        d = s["relative_difference"]
        return math.inf if d is None else abs(d)

    def relative_error(s: dict[str, Any]) -> float:
        return s["standard_error_sum"] / s["estimate_sum"] if s["estimate_sum"] > 0 else 0.0

    def beyond(s: dict[str, Any]) -> bool:
        return s["z"] is None or abs(s["z"]) > 3

    worst = max(big, key=size)
    solver = f"{document['report']['solver']} ({document['solver_choice']})"
    check_seconds = float(summary["seconds"])
    area_weighted = float(summary["area_weighted_mean_abs_relative_difference"])
    return Row(
        scene=name,
        elements=int(document["elements"]),
        solver=solver,
        solve_seconds=wall - check_seconds,
        check_seconds=check_seconds,
        peak_mb=peak_kb / 1024,
        area_weighted=area_weighted,
        worst_name=worst["name"],
        worst_difference=worst["relative_difference"],
        worst_z=worst["z"],
        beyond_all=int(summary["beyond_3_standard_errors"]),
        beyond_big=sum(beyond(s) for s in big),
        big_surfaces=len(big),
        largest_big_error=max(relative_error(s) for s in big),
        meets_area=area_weighted <= AREA_TARGET,
        meets_surfaces=all(size(s) <= SURFACE_TARGET for s in big),
    )


def percent(x: float | None, signed: bool = False) -> str:
    if x is None:
        return "∞ (path tracer 0)"
    return f"{100 * x:+.2f} %" if signed else f"{100 * x:.2f} %"


def table(rows: list[Row]) -> str:
    header = (
        "| scene | elements | solver | solve s | check s | peak MB | area-weighted "
        "| worst big surface (signed, z) | beyond 3 s.e. (all / big) | largest big s.e. "
        "| ≤ 1.5 % / ≤ 3 % |"
    )
    lines = [header, "|" + "---|" * 11]
    for r in rows:
        z = "—" if r.worst_z is None else f"{r.worst_z:+.1f}"
        noisy = " (noisy)" if r.largest_big_error > 0.01 else ""
        lines.append(
            f"| {r.scene} | {r.elements} | {r.solver} | {r.solve_seconds:.1f} "
            f"| {r.check_seconds:.1f} | {r.peak_mb:.0f} | {percent(r.area_weighted)} "
            f"| {r.worst_name} {percent(r.worst_difference, signed=True)}, z {z} "
            f"| {r.beyond_all} / {r.beyond_big} of {r.big_surfaces} "
            f"| {percent(r.largest_big_error)}{noisy} "
            f"| {'yes' if r.meets_area else 'no'} / {'yes' if r.meets_surfaces else 'no'} |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("scenes", nargs="*", type=Path, help="scene files (default: all)")
    parser.add_argument(
        "--binary",
        type=Path,
        default=Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release/radiosity",
        help="the radiosity CLI (default: $CARGO_TARGET_DIR or target, release)",
    )
    parser.add_argument(
        "--target-error",
        type=float,
        default=0.0025,
        help="relative standard error the check sizes each surface for (default 0.0025)",
    )
    parser.add_argument(
        "--samples",
        type=int,
        help="fixed path-traced points per surface instead of --target-error",
    )
    parser.add_argument(
        "--keep-going",
        action="store_true",
        help="report a failed scene under the table and go on (exit status 1 at the end)",
    )
    parser.add_argument("--keep", type=Path, help="keep each scene's solution JSON in DIR")
    parser.add_argument("--timeout", type=float, default=1800, help="seconds per scene")
    argv = sys.argv[1:]
    cut = argv.index("--") if "--" in argv else len(argv)
    args = parser.parse_args(argv[:cut])
    extra: list[str] = argv[cut + 1 :]
    if not args.binary.is_file():
        sys.exit(
            f"accuracy-table: no CLI at {args.binary}: run `cargo build --release -p radiosity-cli`"
        )
    scenes: list[Path] = args.scenes or default_scenes()
    sizing = (
        ["--check-samples", str(args.samples)]
        if args.samples
        else ["--check-target-error", str(args.target_error)]
    )
    rows = []
    failures: list[str] = []
    with tempfile.TemporaryDirectory() as scratch:
        folder = args.keep or Path(scratch)
        folder.mkdir(parents=True, exist_ok=True)
        for scene in scenes:
            print(f"accuracy-table: {scene} ...", file=sys.stderr, flush=True)
            try:
                row = measure(
                    args.binary, scene, sizing, folder / f"{scene.stem}.json", extra, args.timeout
                )
            except RunFailedError as failure:
                if not args.keep_going:
                    sys.exit(f"accuracy-table: {failure}")
                print(f"accuracy-table: {failure}", file=sys.stderr, flush=True)
                failures.append(str(failure).splitlines()[0])
                continue
            print(
                f"  {row.elements} elements, {row.solve_seconds:.1f} s + check "
                f"{row.check_seconds:.1f} s, area-weighted {percent(row.area_weighted)}",
                file=sys.stderr,
                flush=True,
            )
            rows.append(row)
    print(table(rows))
    for line in failures:
        print(f"\n- {line}")
    if failures:
        sys.exit(1)


if __name__ == "__main__":
    main()
