#!/usr/bin/env bash
# Fails if a view-independent stage of the core crate imports from a view-dependent one: the
# solution (meshing, ray casting for form factors, form factors, solvers, refinement) must not
# depend on rendering, so that one solve serves every view and the stages can be read and
# tested in the order data flows (issue "re-layering"). Comment lines are not imports.
set -euo pipefail
cd "$(dirname "$0")/../crates/radiosity/src"
independent=(scene mesh accel formfactor solve hierarchy adaptive.rs sampling.rs)
found="$(grep -rnE '(crate|super)::render\b' "${independent[@]}" | grep -vE '^[^:]+:[0-9]+:\s*//' || true)"
if [ -n "$found" ]; then
  echo "view-independent modules import from render:" >&2
  echo "$found" >&2
  exit 1
fi
echo "layers: no view-independent module imports render"
