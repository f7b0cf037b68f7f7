#!/usr/bin/env bash
# The report of a small sweep renders in headless Chromium (Debian's `chromium`): the page
# loads with no console errors, every figure is a non-empty SVG, and a screenshot is made.
# Then the same for the survey's pages, on a tiny version of the survey study (its own
# text, two maps, 20 s episodes): the ranking, the profiles, the memory scatter and the
# family table are on the rendered page.
set -euo pipefail
cd "$(dirname "$0")/.."
bugnav="$PWD/target/debug/bugnav"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
source .ci/chromium.sh "$work"
"$bugnav" sweep examples/studies/smoke.toml --out "$work/smoke" --jobs 2 > /dev/null
"$bugnav" report "$work/smoke"
# render FOLDER: a screenshot of FOLDER's report page and its rendered DOM, with the
# browser's console in console.log.
render() {
    local page="file://$1/report/index.html"
    timeout 120 chromium "${flags[@]}" --window-size=1200,2400 --screenshot="$work/shot.png" "$page" 2> "$work/console.log" || true
    timeout 120 chromium "${flags[@]}" --virtual-time-budget=2000 --dump-dom "$page" > "$work/dom.html" 2>> "$work/console.log"
}
render "$work/smoke"
python3 - "$work" <<'PY'
import re, sys, os
work = sys.argv[1]
sys.path.insert(0, ".ci")
import browser_checks
browser_checks.no_console_errors(work)
dom = open(f"{work}/dom.html", errors="replace").read()
figures = re.findall(r"<figure\b.*?</figure>", dom, re.S)
assert len(figures) >= 4, f"only {len(figures)} figures in the rendered page"
for k, f in enumerate(figures):
    svg = re.search(r"<svg\b.*?</svg>", f, re.S)
    assert svg, f"figure {k} has no svg"
    shapes = len(re.findall(r"<(rect|path|circle|polyline|polygon|line)\b", svg.group(0)))
    assert shapes > 5, f"figure {k} is an empty svg ({shapes} shapes)"
shot = f"{work}/shot.png"
browser_checks.screenshot(shot, 10_000, "no screenshot")
tables = len(re.findall(r"<table\b", dom))
print(f"chromium: the report loads with no console errors; {len(figures)} figures, each a non-empty SVG; {tables} tables; screenshot {os.path.getsize(shot)} bytes")
PY

# The survey's pages, on the survey study itself made tiny.
sed -e 's/generated = 1000 }/generated = 2 }/' -e 's/^time_limit = 300.0/time_limit = 20.0/' \
    examples/studies/survey.toml > "$work/survey-tiny.toml"
grep -q 'generated = 2 }' "$work/survey-tiny.toml"
"$bugnav" sweep "$work/survey-tiny.toml" --out "$work/survey" --jobs 2 > /dev/null
"$bugnav" report "$work/survey"
render "$work/survey"
python3 - "$work" <<'PY'
import re, sys, os
work = sys.argv[1]
sys.path.insert(0, ".ci")
import browser_checks
browser_checks.no_console_errors(work)
dom = open(f"{work}/dom.html", errors="replace").read()
for part in ["survey-ranking", "survey-family", "survey-conclusions", "survey_profiles.svg", "survey_memory.svg"]:
    assert f'id="{part}"' in dom, f"{part} is not on the rendered survey page"
for fig in ["survey_profiles.svg", "survey_memory.svg"]:
    f = re.search(r'<figure id="' + re.escape(fig) + r'".*?</figure>', dom, re.S)
    assert f, fig
    shapes = len(re.findall(r"<(rect|path|circle)\b", f.group(0)))
    assert shapes > 40, f"{fig}: only {shapes} shapes"
ranking = re.findall(r'<table class="survey">', dom)
assert len(ranking) == 6, f"{len(ranking)} ranking tables, expected one per noise axis"
browser_checks.screenshot(f"{work}/shot.png", 10_000, "no screenshot of the survey page")
print(f"chromium: the survey page loads with no console errors; {len(ranking)} ranking tables, the profiles, the memory scatter and the family table")
PY
