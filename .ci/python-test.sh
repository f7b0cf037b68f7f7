#!/usr/bin/env bash
# The Python package (docs/python.md) on a fresh virtual environment: the README's
# `pip install .` (maturin builds the native module from PyPI's maturin), the pytest
# suite and the API's doctests, then the Bug0 example as a script and as a notebook
# (executed with nbclient).
#
#   bash .ci/python-test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 -m venv "$work/venv"
py="$work/venv/bin/python"
pip=("$py" -m pip install --quiet --disable-pip-version-check)
"${pip[@]}" pytest==9.2.0 pandas==3.1.2 pyarrow==26.0.1 matplotlib==3.11.2 \
    nbclient==0.11.0 nbformat==5.11.1 ipykernel==7.4.0
echo "-- pip install . (the README's command)"
"${pip[@]}" .
"$py" -c "import bugnav; print(bugnav.run(bugnav.load_map('examples/maps/one_wall.toml'), 'bug2').summary['outcome'])" \
    | tee "$work/outcome"
grep -qx reached_goal "$work/outcome"
echo "-- the native module's AVX scans hold no SSE instructions (they stall it: bench/avx_mixing.py)"
if [ "$(uname -m)" = x86_64 ]; then
  python3 bench/avx_mixing.py $(find "$work/venv" -name '_native*.so')
fi
echo "-- pytest"
export OPENBLAS_NUM_THREADS=1
"$py" -m pytest -q python/tests
"$py" -m pytest -q --doctest-modules --pyargs bugnav
echo "-- the example: Bug0 against com and alg2, as a script and as a notebook"
"$py" examples/python/bug0.py --maps 100 --out "$work/bug0"
test -s "$work/bug0/success_vs_drift.png"
(cd examples/python && "$py" - <<'PY'
import nbformat
from nbclient import NotebookClient

nb = nbformat.read("bug0.ipynb", as_version=4)
NotebookClient(nb, timeout=600, kernel_name="python3").execute()
images = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs
          if "image/png" in o.get("data", {})]
svgs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs
        if "image/svg+xml" in o.get("data", {})]
assert images and svgs, "the notebook drew no plot or no run picture"
print(f"bug0.ipynb: {len(nb.cells)} cells ran; {len(svgs)} run picture, {len(images)} plot")
PY
)
