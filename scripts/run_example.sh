#!/usr/bin/env bash
# Install, build and run the default example: 3D Hertz contact of an elastic
# hemisphere on a rigid plane (data/hertz_sphere.toml, 0.5e6 dofs) solved by
# TNNMG; prints the iteration table and the comparison with Hertz's formulas
# and writes out/hertz_sphere.xdmf (ParaView) and the report out/hertz_sphere.json.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh
build/apps/contactmg run data/hertz_sphere.toml --output out --json out/hertz_sphere.json
