#!/usr/bin/env python3
"""Fails if the core crate's modules import against the order data flows through them.

The top-level modules of `crates/radiosity/src` are layers, listed below from the bottom up
(docs/architecture.md says what each holds). A module may import only from the layers listed
before it, so the module graph has no cycles, and the view-independent stages (mesh, form
factors, solvers) cannot reach into lighting or rendering: one solve serves every view.

Inside a folder, two sibling files may not import each other (a cycle between files); a child
may use its parent `mod.rs`, which declares it. Test code (`#[cfg(test)]` modules) counts
too, except that it may use `crate::io` to load scenes and its siblings to set up a case.

Run it from anywhere: `scripts/check-layers.py`. It prints each violation as
`file:line: what`, and exits 1 if there is any.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

LAYERS = [
    "progress",
    "error",
    "memory",
    "sampling",
    "scene",
    "mesh",
    "accel",
    "sources",
    "formfactor",
    "solve",
    "shade",
    "light",
    "render",
    "pipeline",
    "check",
    "io",
    "tools",
]
RANK = {name: rank for rank, name in enumerate(LAYERS)}
SRC = Path(__file__).resolve().parent.parent / "crates" / "radiosity" / "src"
PATH = re.compile(r"\b(crate|super)((?:::[a-z_][a-z0-9_]*)+)")
# `use crate::{a, b::c}` and `use super::{a, b}`: the braces list several paths.
BRACED = re.compile(r"\b(crate|super)::\{([^}]*)\}")


def top_module(path: Path) -> str:
    first = path.relative_to(SRC).parts[0]
    return first.removesuffix(".rs")


def code_lines(path: Path):
    """(line number, text, in test code) for each line that is not a comment."""
    in_test = False
    depth_at_test = None
    depth = 0
    pending_test = False
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        stripped = line.strip()
        if stripped.startswith("//"):
            continue
        if stripped.startswith("#[cfg(test)]"):
            pending_test = True
        if pending_test and "{" in stripped and not in_test:
            in_test, depth_at_test, pending_test = True, depth, False
        yield number, line, in_test
        depth += line.count("{") - line.count("}")
        if in_test and depth_at_test is not None and depth <= depth_at_test:
            in_test, depth_at_test = False, None


def imported_paths(line: str):
    """The `crate::...`/`super::...` paths a line names, as lists of segments."""
    for root, inner in BRACED.findall(line):
        for item in inner.split(","):
            segments = [s for s in item.strip().split("::") if s and s != "self"]
            if segments and re.fullmatch(r"[a-z_][a-z0-9_]*", segments[0]):
                yield root, segments
    for root, rest in PATH.findall(BRACED.sub("", line)):
        yield root, rest.strip(":").split("::")


def module_file(folder: Path, name: str) -> Path | None:
    for candidate in (folder / f"{name}.rs", folder / name / "mod.rs"):
        if candidate.exists():
            return candidate
    return None


def main() -> int:
    problems: list[str] = []
    files = sorted(SRC.rglob("*.rs"))
    sibling_uses: dict[Path, set[Path]] = {}
    for path in files:
        if path.parent == SRC and path.name == "lib.rs":
            continue
        layer = top_module(path)
        if layer not in RANK:
            problems.append(f"{path}: module {layer!r} is not in the list of layers")
            continue
        here = path.parent if path.name == "mod.rs" else path.with_suffix("")
        parent_folder = here.parent
        for number, line, in_test in code_lines(path):
            for root, segments in imported_paths(line):
                if root == "crate":
                    target = segments[0]
                    if target == layer or target not in RANK:
                        continue
                    if in_test and target == "io":
                        continue
                    if RANK[target] > RANK[layer]:
                        problems.append(
                            f"{path.relative_to(SRC)}:{number}: {layer} (layer {RANK[layer]}) "
                            f"imports {target} (layer {RANK[target]}), a later stage"
                        )
                elif path.name != "mod.rs" and not in_test:
                    # `super::x` from a file names a sibling file x (or an item of mod.rs).
                    sibling = module_file(parent_folder, segments[0])
                    if sibling is not None and sibling != path:
                        sibling_uses.setdefault(path, set()).add(sibling)
    for a, targets in sibling_uses.items():
        for b in targets:
            if a in sibling_uses.get(b, set()) and str(a) < str(b):
                problems.append(
                    f"{a.relative_to(SRC)} and {b.relative_to(SRC)} import each other"
                )
    for problem in problems:
        print(problem, file=sys.stderr)
    if problems:
        print(f"layers: {len(problems)} violation(s); the order is {' < '.join(LAYERS)}",
              file=sys.stderr)
        return 1
    print(f"layers: {len(files)} files, every import goes down the order {' < '.join(LAYERS)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
