#!/usr/bin/env bash
# The browser simulator (docs/web.md) in headless Chromium: `bugnav web` writes one page
# with the WebAssembly module inlined; opened from a file with reversal.toml and alg2,
# without noise and with the page's odometry, distance and false-positive noise, the
# episode is `bugnav run`'s for the same seed and noise: the same outcome, tick, hits,
# leaves and reversals, and every tick's true pose equal bit for bit (a hash of them);
# the page is under 1.5 MB, loads with no console errors, and draws six robots (the
# time a frame takes is printed); a screenshot is checked not blank.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked -p bugnav-wasm --target wasm32-unknown-unknown
bugnav="$PWD/target/debug/bugnav"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
source .ci/chromium.sh "$work"
"$bugnav" web --out "$work/web"
"$bugnav" run --map examples/maps/reversal.toml --algo alg2 --seed 0 --out "$work/run" > /dev/null
"$bugnav" run --map examples/maps/reversal.toml --algo alg2 --seed 3 --out "$work/noisy" \
  --noise odometry_sigma=0.05,distance_sigma=1 --false-positive 0.001 > /dev/null
page="file://$work/web/index.html"
timeout 120 chromium "${flags[@]}" --virtual-time-budget=30000 --dump-dom "$page#map=reversal.toml&algos=alg2&speed=64&seed=0" > "$work/run.html" 2> "$work/console.log"
timeout 120 chromium "${flags[@]}" --virtual-time-budget=30000 --dump-dom "$page#map=reversal.toml&algos=alg2&speed=64&seed=3&odometry_sigma=0.05&distance_sigma=1&false_positive=0.001" > "$work/noisy.html" 2>> "$work/console.log"
timeout 120 chromium "${flags[@]}" --virtual-time-budget=5000 --dump-dom "$page#map=mirrored_g.toml&algos=com,com1,bug2,alg1,alg2,distbug&measure" > "$work/six.html" 2>> "$work/console.log"
timeout 120 chromium "${flags[@]}" --window-size=1150,820 --virtual-time-budget=4000 --screenshot="$work/shot.png" "$page#map=reversal.toml&speed=4" 2>> "$work/console.log" || true
python3 - "$work" <<'PY'
import html, json, os, re, struct, sys
work = sys.argv[1]
sys.path.insert(0, ".ci")
import browser_checks
browser_checks.no_console_errors(work)
size = os.path.getsize(f"{work}/web/index.html")
assert size < 1.5e6, f"the page is {size} bytes"
def same_episode(name):
    """The page's episode against the command's: its summary, and its pose hash."""
    dom = open(f"{work}/{name}.html", errors="replace").read()
    assert 'id="error"></p>' in dom, re.search(r'id="error">[^<]*', dom).group(0)
    done = re.search(r'data-done="([^"]+)"', dom)
    assert done, f"{name}: the episode did not play to its end"
    web = json.loads(html.unescape(done.group(1)))[0]
    cli = json.load(open(f"{work}/{name}/summary.json"))
    for k in ["outcome", "ticks", "hits", "leaves", "reversals"]:
        assert web[k] == cli[k], f"{name}: {k}: the browser says {web[k]}, bugnav run {cli[k]}"
    # The true poses of the command's trajectory (its floats print exactly), hashed as
    # the page hashes them: FNV-1a of each tick's x, y and heading as bits.
    h = 0xcbf29ce484222325
    for line in open(f"{work}/{name}/trajectory.csv").read().splitlines()[1:]:
        for v in line.split(",")[2:5]:
            for b in struct.pack("<d", float(v)):
                h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    assert web["pose_hash"] == f"{h:016x}", (
        f"{name}: the browser's poses differ from bugnav run's (hash {web['pose_hash']} against {h:016x})")
    return web
web = same_episode("run")
noisy = same_episode("noisy")
six = open(f"{work}/six.html", errors="replace").read()
ms = re.search(r'data-draw-ms="([0-9.]+)"', six)
assert ms, "the six-robot page did not draw"
ms = float(ms.group(1))  # a figure to print, not a timed check (it depends on the machine's load)
shot = f"{work}/shot.png"
browser_checks.screenshot(shot, 20_000, "no screenshot, or a blank one")
print(f"chromium: the browser's alg2 in reversal.toml is bugnav run's, every pose bit for bit: "
      f"{web['outcome']} at tick {web['ticks']} ({web['hits']} hits, {web['leaves']} leaves, {web['reversals']} reversal), "
      f"and with noise {noisy['outcome']} at tick {noisy['ticks']} ({noisy['hits']} hits, {noisy['leaves']} leaves); "
      f"page {size // 1024} KB; six robots drawn in {ms:.2f} ms a frame")
PY
