#!/usr/bin/env bash
# replay.html plays in headless Chromium (Debian's `chromium`): the page of `bugnav run`
# for reversal.toml and alg2 loads from a file with no console errors, and its play
# button (pressed by the page's #play=SPEED address, as a click would) moves the robot
# and runs the slider to the last tick, the run's end state shown; a screenshot is taken
# and checked not to be blank.
set -euo pipefail
cd "$(dirname "$0")/.."
bugnav="$PWD/target/debug/bugnav"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
source .ci/chromium.sh "$work"
"$bugnav" run --map examples/maps/reversal.toml --algo alg2 --out "$work/run" > /dev/null
page="file://$work/run/replay.html"
timeout 120 chromium "${flags[@]}" --virtual-time-budget=1000 --dump-dom "$page" > "$work/start.html" 2> "$work/console.log"
timeout 120 chromium "${flags[@]}" --virtual-time-budget=30000 --dump-dom "$page#play=64" > "$work/end.html" 2>> "$work/console.log"
timeout 120 chromium "${flags[@]}" --window-size=1000,900 --virtual-time-budget=3000 --screenshot="$work/shot.png" "$page#play=16" 2>> "$work/console.log" || true
python3 - "$work" <<'PY'
import json, os, re, sys
work = sys.argv[1]
sys.path.insert(0, ".ci")
import browser_checks
browser_checks.no_console_errors(work)
summary = json.load(open(f"{work}/run/summary.json"))
def state(name):
    dom = open(f"{work}/{name}", errors="replace").read()
    frame = re.search(r'data-frame="(\d+)"', dom)
    robot = re.search(r'<g id="robot" transform="([^"]+)"', dom)
    slider = re.search(r'<input id="slider"[^>]*>', dom)
    hud = re.search(r'<div id="hud">([^<]*)', dom)
    assert frame and robot and slider and hud, f"{name}: the player did not start"
    return int(frame.group(1)), robot.group(1), slider.group(0), hud.group(1)
f0, r0, _, _ = state("start.html")
f1, r1, slider, hud = state("end.html")
assert f0 == 0, f"the page starts at frame {f0}"
assert f1 == summary["ticks"], f"play stopped at frame {f1}, not the last tick {summary['ticks']}"
assert f'max="{summary["ticks"]}"' in slider, slider
assert r1 != r0, "the robot did not move"
assert summary["outcome"] in hud and f'tick {summary["ticks"]} / {summary["ticks"]}' in hud, hud
shot = f"{work}/shot.png"
browser_checks.screenshot(shot, 10_000, "no screenshot, or a blank one")
print(f"chromium: replay.html plays to tick {f1} ({summary['outcome']}); the robot moved from {r0} to {r1}; screenshot {os.path.getsize(shot)} bytes")
PY
