#!/usr/bin/env bash
# The package as a user installs it: build the wheel, install it into a fresh virtual environment in a temporary
# folder away from the checkout, and run `demwarp --version` and a tiny scene there (.ci/run runs this first).
#   bash tools/check_wheel.sh
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
python3 -m pip wheel --quiet --no-deps -w "$work/dist" "$root"
python3 -m venv "$work/venv"
"$work/venv/bin/python" -m pip install --quiet "$work"/dist/demwarp-*.whl
cp "$root/scenarios/bed_small.yaml" "$work/tiny.yaml"
cd "$work"
venv/bin/demwarp --version
venv/bin/python - "$work" <<'PY'
import pathlib, sys
import demwarp, demwarp.kernels
where = pathlib.Path(demwarp.__file__).resolve()
if not str(where).startswith(str(pathlib.Path(sys.argv[1]).resolve())):
    sys.exit(f"check_wheel: demwarp imported from {where}, not from the wheel")
PY
venv/bin/demwarp tiny.yaml --device cpu --quiet --out runs/tiny --set grains.count=200 --set output.vtk=false
test -f runs/tiny/result.h5
echo "check_wheel: the wheel installs and runs a tiny scene"
