#!/usr/bin/env bash
# The results files read right in the tools researchers use: pandas, polars and DuckDB
# (and pyarrow) read runs.csv and runs.parquet with no options, and every column gets
# the same type in all readings, the type docs/results.md gives it. Counts are signed,
# so `hits - leaves` is a negative number, not a wrapped one.
#
#   bash .ci/results-readers.sh            (after `cargo build`; installs the readers with pip)
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet --disable-pip-version-check --root-user-action=ignore \
    pandas==3.1.2 polars==2.2.0 duckdb==2.0.1 pyarrow==26.0.1
bugnav="$PWD/target/debug/bugnav"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$bugnav" sweep examples/studies/smoke.toml --out "$work/smoke" --jobs 2 > /dev/null 2>&1
# A second study with what the smoke study lacks: a combination cell (its noise_level is
# NaN), a sweep over a probability axis, and fixed background noise.
cat > "$work/kinds.toml" <<'TOML'
name = "kinds"
seed = 3
time_limit = 30.0

[[experiment]]
name = "combined"
algorithms = ["alg1", "com1"]
environments = { generated = 3 }
combinations = [{}, { odometry_sigma = 0.1, false_positive = 0.01 }, { distance_sigma = 0.5 }]
trials = 2

[[experiment]]
name = "fp"
algorithms = ["alg2"]
environments = { generated = 3, first_seed = 10 }
noise = { false_positive = [0.0, 0.005], range_sigma = [0.01] }
trials = 1
TOML
"$bugnav" sweep "$work/kinds.toml" --out "$work/kinds" --jobs 2 > /dev/null 2>&1
python3 .ci/results_readers.py "$work/smoke" "$work/kinds"
