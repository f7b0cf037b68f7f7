#!/usr/bin/env bash
# A long fuzz campaign: the four fuzz tests of the test suite (native map TOML, ROS
# map_server YAML + PGM/PNG images, study TOML, results folders) with many more inputs, in
# a release build.
# Each input runs in a child process under an address-space limit and a timeout (see
# crates/bugnav-cli/tests/fuzzing/mod.rs). Prints, per format, the inputs tried and the
# panics, aborts and hangs (and property violations); failing inputs are saved under
# $TMPDIR/bugnav-fuzz-failures/ and listed.
# Usage: FUZZ_INPUTS=1000000 FUZZ_SEED=7 FUZZ_JOBS=2 bash bench/fuzz.sh
set -euo pipefail
cd "$(dirname "$0")/.."
export BUGNAV_FUZZ_INPUTS="${FUZZ_INPUTS:-1000000}"
# Another seed than the test suite's, so that a campaign explores new inputs.
export BUGNAV_FUZZ_SEED="${FUZZ_SEED:-195955294}"
export BUGNAV_FUZZ_JOBS="${FUZZ_JOBS:-2}"
cargo build --release -q -p bugnav-cli --tests
status=0
for t in fuzz_maps fuzz_mapserver fuzz_studies fuzz_results; do
    start=$(date +%s)
    if ! out=$(cargo test --release -q -p bugnav-cli --test "$t" -- --nocapture 2>&1); then
        status=1
    fi
    echo "$out" | grep -E '^(fuzz |panic on|abort on|hang on|violation on)' || echo "$out" | tail -20
    echo "  ($t: $(( $(date +%s) - start )) s wall)"
done
exit $status
