#!/usr/bin/env python3
"""Extract the published numbers of McGuire, de Croon & Tuyls,
"A Comparative Study of Bug Algorithms for Robot Navigation", from the paper's
TeX source (matlab2tikz / pgfplots data inline) into paper_figures.toml.

Usage (from anywhere; standard library only):

    python3 extract_paper_figures.py path/to/paper.tex [path/to/output.toml]

The paper's LaTeX source (comparative-study-of-bug-algorithms.tex, from the
paper's arXiv source) is not part of the repository: give its path. The output
defaults to paper_figures.toml next to this script.

What is parsed
--------------
* every figure / figure* environment, numbered in order of appearance (this is
  how LaTeX numbers them; the appendix figure gets the "B." prefix that
  elsarticle's \\appendix puts in front of the un-reset counter);
* inside a figure: the \\subfloat[...] openings (-> sub-figure letters a, b, ...),
  the \\label, and each pgfplots axis;
* bar axes: \\addplot[ybar ...] table rows "x y" -> one bar each; the x position
  is mapped to the algorithm through the axis' xtick/xticklabels, the series to
  the noise level through the \\addlegendentry that follows it;
* box-plot axes (matlab2tikz export of aboxplot.m): per x position the dotted
  whisker line (lower/upper whisker), the \\draw ... rectangle (Q1/Q3), the
  "line width=1.0pt" line (median), the single mark without "mark size" (mean)
  and the "mark size=0.5pt" marks (outliers);
* appendix C tables: the bootstrap 0/1 matrices and the slope/intercept/R2
  regression tables.

Every number is written exactly as it appears in the TeX (only integers get a
".0" so that they are TOML floats), with the 1-based line number it came from.
The script also runs the cross-checks listed in the brief and writes their
results into the header of the TOML; it exits non-zero if a check fails.
"""

import math
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_OUT = os.path.join(HERE, "paper_figures.toml")

ALGO = {
    "wf": "wf", "com": "com", "com1": "com1", "ibug": "com1", "i_bug": "com1",
    "bug2": "bug2", "alg1": "alg1", "alg2": "alg2",
}

# Which experiment a data figure belongs to (by \label); the FP/FN figure is
# split by the sub-figure caption.
EXPERIMENT_BY_LABEL = {
    "fig:resultsbugnonoise": "perfect",
    "fig:resultsbugwithnoise": "odometry",
    "fig:resultsbugwithrangenoise": "distance_noise",
}

# Levels the paper's legends should carry (paper units), used to validate the
# parsed legends and to document the FN typo.
EXPECTED_PAPER_LEVELS = {
    "odometry": [0.0, 0.05, 0.10, 0.15, 0.20],
    "false_positive": [0.0, 0.005, 0.010, 0.015, 0.020, 0.025],
    "false_negative": [0.0, 0.2, 0.4, 0.6, 0.8, 1.0],
    "distance_noise": [0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
}

REGRESSION_TABLES = {
    # label: (experiment, kind, what was regressed)
    "table:linregodometry": ("odometry", "linear", "normalised trajectory length vs odometry sigma"),
    "table:logregodometry": ("odometry", "logistic", "success vs odometry sigma"),
    "table:linregFP": ("false_positive", "linear", "normalised trajectory length vs p(FP)"),
    "table:logregFP": ("false_positive", "logistic", "success vs p(FP)"),
    "table:linregFN": ("false_negative", "linear", "normalised trajectory length vs p(FN)"),
    "table:logregFN": ("false_negative", "logistic", "success vs p(FN)"),
    "table:linregRange": ("distance_noise", "linear", "normalised trajectory length vs DT sigma"),
    "table:logregRange": ("distance_noise", "logistic", "success vs DT sigma"),
}
BOOTSTRAP_TABLES = {
    "table:bootstraptrajectory": "trajectory_length",
    "table:bootstrapsuccess": "success_rate",
}


# --------------------------------------------------------------------------
# TeX reading helpers
# --------------------------------------------------------------------------

def strip_comment(line):
    """Remove a TeX comment: everything from the first unescaped %."""
    out = []
    i = 0
    while i < len(line):
        c = line[i]
        if c == "\\" and i + 1 < len(line):
            out.append(line[i:i + 2])
            i += 2
            continue
        if c == "%":
            break
        out.append(c)
        i += 1
    return "".join(out)


class Source:
    """The comment-stripped TeX as one string, with offset -> line mapping."""

    def __init__(self, path):
        with open(path, encoding="utf-8") as fh:
            self.raw_lines = fh.read().split("\n")
        parts = []
        self.line_start = []
        pos = 0
        for ln in self.raw_lines:
            s = strip_comment(ln)
            self.line_start.append(pos)
            parts.append(s)
            pos += len(s) + 1
        self.text = "\n".join(parts)

    def line_of(self, offset):
        lo, hi = 0, len(self.line_start) - 1
        while lo < hi:
            mid = (lo + hi + 1) // 2
            if self.line_start[mid] <= offset:
                lo = mid
            else:
                hi = mid - 1
        return lo + 1  # 1-based


def balanced(text, start, open_ch, close_ch):
    """Return index just after the bracket group that opens at text[start]."""
    assert text[start] == open_ch, (text[start:start + 20], open_ch)
    depth = 0
    i = start
    while i < len(text):
        c = text[i]
        if c == "\\":
            i += 2
            continue
        if c == open_ch:
            depth += 1
        elif c == close_ch:
            depth -= 1
            if depth == 0:
                return i + 1
        i += 1
    raise ValueError("unbalanced group at %d" % start)


def split_braced_list(s):
    """'{{WF},{Com}}' or '{1,2,3}' -> ['WF', 'Com'] / ['1','2','3']."""
    s = s.strip()
    if s.startswith("{") and s.endswith("}"):
        s = s[1:-1]
    items, depth, cur = [], 0, []
    for c in s:
        if c == "{":
            depth += 1
            if depth == 1:
                continue
        elif c == "}":
            depth -= 1
            if depth == 0:
                continue
        if c == "," and depth == 0:
            items.append("".join(cur).strip())
            cur = []
        else:
            cur.append(c)
    if cur:
        items.append("".join(cur).strip())
    return items


def axis_option(opts, key):
    m = re.search(r"(?<![\w ])" + re.escape(key) + r"\s*=\s*", opts)
    if not m:
        return None
    i = m.end()
    if opts[i] == "{":
        j = balanced(opts, i, "{", "}")
        return opts[i:j]
    j = opts.find(",", i)
    return opts[i:j if j >= 0 else len(opts)].strip()


# --------------------------------------------------------------------------
# Structure: figures, tables, sub-figures, axes
# --------------------------------------------------------------------------

def find_environments(src):
    """Figures and tables in order, with LaTeX-style numbers."""
    text = src.text
    appendix_at = text.find("\\appendix")
    # Section letters after \appendix: count numbered \section{ (not \section*).
    appendix_sections = [m.start() for m in re.finditer(r"\\section\{", text)
                         if appendix_at >= 0 and m.start() > appendix_at]

    def appendix_prefix(off):
        if appendix_at < 0 or off < appendix_at:
            return ""
        n = sum(1 for s in appendix_sections if s < off)
        return "%s." % chr(ord("A") + n - 1) if n > 0 else ""

    envs = []
    counters = {"figure": 0, "table": 0}
    for m in re.finditer(r"\\begin\{(figure|table)\*?\}", text):
        kind = m.group(1)
        end = text.find("\\end{%s" % kind, m.end())
        body = text[m.start():end]
        counters[kind] += 1
        labels = re.findall(r"\\label\{([^}]*)\}", body)
        envs.append({
            "kind": kind,
            "number": appendix_prefix(m.start()) + str(counters[kind]),
            "start": m.start(),
            "end": end,
            "line_start": src.line_of(m.start()),
            "line_end": src.line_of(end),
            "labels": labels,
            "label": labels[-1] if labels else None,
        })
    return envs


def subfloats(src, fig):
    """List of (offset, letter, caption, content_start, content_end)."""
    text = src.text
    out = []
    pos = fig["start"]
    letter = 0
    while True:
        m = re.compile(r"\\subfloat\[").search(text, pos, fig["end"])
        if not m:
            break
        cap_end = balanced(text, m.end() - 1, "[", "]")
        caption = text[m.end():cap_end - 1]
        brace = text.index("{", cap_end)
        body_end = balanced(text, brace, "{", "}")
        out.append({
            "offset": m.start(),
            "letter": "abcdefghijklmnopqrstuvwxyz"[letter],
            "caption": caption,
            "body": (brace, body_end),
            "line": src.line_of(m.start()),
        })
        letter += 1
        pos = cap_end
    return out


ROW_RE = re.compile(r"^\s*([-+0-9.eE]+)\s+([-+0-9.eE]+)\s*\\\\\s*$")


def parse_axis(src, start, end):
    """Parse one axis environment: options and the ordered plot items."""
    text = src.text
    ob = text.index("[", start)
    oe = balanced(text, ob, "[", "]")
    opts = text[ob + 1:oe - 1]
    items = []
    pat = re.compile(
        r"\\addplot\s*(?P<popt>\[[^\]]*\])?\s*table\s*\[[^\]]*\]\s*\{(?P<rows>.*?)\};"
        r"|\\draw\s*\[(?P<dopt>[^\]]*)\]\s*\(axis cs:(?P<x1>[^,]+),(?P<y1>[^)]+)\)\s*rectangle\s*"
        r"\(axis cs:(?P<x2>[^,]+),(?P<y2>[^)]+)\);"
        r"|\\addlegendentry\{(?P<leg>(?:[^{}]|\{[^{}]*\})*)\}",
        re.S)
    for m in pat.finditer(text, oe, end):
        if m.group("rows") is not None:
            rows = []
            rs = m.start("rows")
            for k, ln in enumerate(m.group("rows").split("\n")):
                off = rs + sum(len(x) + 1 for x in m.group("rows").split("\n")[:k])
                r = ROW_RE.match(ln)
                if r:
                    rows.append((r.group(1), r.group(2), src.line_of(off)))
            items.append({"type": "plot", "opts": (m.group("popt") or "")[1:-1],
                          "rows": rows, "line": src.line_of(m.start())})
        elif m.group("dopt") is not None:
            items.append({"type": "rect", "opts": m.group("dopt"),
                          "x1": m.group("x1").strip(), "y1": m.group("y1").strip(),
                          "x2": m.group("x2").strip(), "y2": m.group("y2").strip(),
                          "line": src.line_of(m.start())})
        else:
            items.append({"type": "legend", "text": m.group("leg"),
                          "line": src.line_of(m.start())})
    xtick = axis_option(opts, "xtick")
    xticklabels = axis_option(opts, "xticklabels")
    ticks = {}
    if xtick and xticklabels:
        for t, lab in zip(split_braced_list(xtick), split_braced_list(xticklabels)):
            ticks[float(t)] = lab
    return {"opts": opts, "items": items, "ticks": ticks,
            "ylabel": axis_option(opts, "ylabel"),
            "line": src.line_of(start)}


def algo_of(label):
    key = re.sub(r"[^a-z0-9_]", "", label.lower())
    if key not in ALGO:
        raise ValueError("unknown algorithm tick label %r" % label)
    return ALGO[key]


def tick_for(ticks, x):
    xs = float(x)
    best = min(ticks, key=lambda t: abs(t - xs))
    if abs(best - xs) > 0.35:
        raise ValueError("x=%s not near a tick" % x)
    return ticks[best]


def legend_value(leg):
    t = re.sub(r"\\text\{([^}]*)\}", r"\1", leg)
    m = re.search(r"=\s*([0-9]*\.?[0-9]+)", t)
    if not m:
        raise ValueError("cannot read a level from legend %r" % leg)
    return m.group(1)


# --------------------------------------------------------------------------
# Extraction
# --------------------------------------------------------------------------

def experiment_for(fig, sub):
    lab = fig["label"]
    if lab in EXPERIMENT_BY_LABEL:
        return EXPERIMENT_BY_LABEL[lab]
    if lab == "fig:resultsbugwithFP":
        if "(FP)" in sub["caption"]:
            return "false_positive"
        if "(FN)" in sub["caption"]:
            return "false_negative"
    raise ValueError("no experiment for %s %s" % (lab, sub and sub["caption"]))


def convert_level(experiment, paper_str, index, notes):
    """Paper legend value -> bugnav units. Returns (level, paper_value)."""
    v = float(paper_str)
    expected = EXPECTED_PAPER_LEVELS[experiment]
    if experiment == "false_negative" and paper_str == "0.10" and index == len(expected) - 1:
        notes.append("FN legend of the 6th series reads 'p=0.10' (line %s); the sequence "
                     "0.0,0.2,...,0.8 and the text (p(FN)=1.0) show it is 1.0: recorded as level 1.0.")
        v = 1.0
    if abs(v - expected[index]) > 1e-12:
        raise ValueError("%s legend #%d = %s, expected %s" % (experiment, index, paper_str, expected[index]))
    if experiment == "false_positive":
        return round(v / 10.0, 10), v
    return v, v


def extract(src):
    envs = find_environments(src)
    figures = [e for e in envs if e["kind"] == "figure"]
    tables = [e for e in envs if e["kind"] == "table"]
    success, length, notes, figure_rows = [], [], [], []

    for fig in figures:
        subs = subfloats(src, fig)
        axes = [(m.start(), m.end()) for m in
                re.finditer(r"\\begin\{axis\}", src.text[:fig["end"]]) if m.start() > fig["start"]]
        fig_info = {"fig": fig, "subs": subs, "bars": 0, "boxes": 0, "missing": [], "stats": set()}
        for sub in subs:
            b0, b1 = sub["body"]
            body = src.text[b0:b1]
            if "\\begin{axis}" not in body and (re.search(r"\\input\{\s*\}", body) or
                                                 re.search(r"\\include(graphics|svg)(\[[^\]]*\])?\{\s*\}", body)):
                fig_info["missing"].append(sub)
        for a_start, _ in axes:
            a_end = src.text.index("\\end{axis}", a_start)
            sub = None
            for s in subs:
                if s["body"][0] <= a_start < s["body"][1]:
                    sub = s
            ax = parse_axis(src, a_start, a_end)
            letter = sub["letter"] if sub else ""
            figname = "Fig. %s%s" % (fig["number"], letter)
            experiment = experiment_for(fig, sub)
            bar_plots = [i for i in ax["items"] if i["type"] == "plot" and "ybar" in i["opts"]]
            if bar_plots:
                # series -> legend entry that follows it (before the next ybar series)
                seq = [i for i in ax["items"] if (i["type"] == "plot" and "ybar" in i["opts"]) or i["type"] == "legend"]
                series = []
                for it in seq:
                    if it["type"] == "plot":
                        series.append([it, None])
                    elif series and series[-1][1] is None:
                        series[-1][1] = it
                for k, (plot, leg) in enumerate(series):
                    if experiment == "perfect":
                        if leg is not None:
                            raise ValueError("unexpected legend in perfect figure")
                        level, paper_level, legtxt = 0.0, 0.0, None
                    else:
                        legtxt = leg["text"]
                        nb = []
                        level, paper_level = convert_level(experiment, legend_value(legtxt), k, nb)
                        notes.extend(n % leg["line"] for n in nb)
                    for x, y, line in plot["rows"]:
                        tick = tick_for(ax["ticks"], x)
                        success.append({
                            "figure": figname, "label": fig["label"], "experiment": experiment,
                            "algorithm": algo_of(tick), "level": level, "paper_level": paper_level,
                            "success_percent": y, "source_line": line,
                            "tick_label": tick, "x": x, "legend": legtxt,
                            "legend_line": leg["line"] if leg else None,
                        })
                        fig_info["bars"] += 1
            else:
                boxes = extract_boxes(ax)
                for xpos in sorted(boxes):
                    b = boxes[xpos]
                    tick = tick_for(ax["ticks"], xpos)
                    e = {"figure": figname, "label": fig["label"], "experiment": experiment,
                         "algorithm": algo_of(tick), "level": 0.0 if experiment == "perfect" else None,
                         "tick_label": tick}
                    e.update(b)
                    if e["level"] is None:
                        raise ValueError("box plot without level mapping")
                    length.append(e)
                    fig_info["boxes"] += 1
                    fig_info["stats"].update(k for k in ("median", "q1", "q3", "lower_whisker",
                                                         "upper_whisker", "mean", "outliers") if k in b)
        figure_rows.append(fig_info)

    regression, bootstrap = extract_tables(src, tables)
    return envs, figure_rows, success, length, regression, bootstrap, notes


def extract_boxes(ax):
    boxes = {}

    def box(x):
        key = round(float(x))
        return boxes.setdefault(key, {"lines": {}})

    for it in ax["items"]:
        if it["type"] == "rect":
            xc = (float(it["x1"]) + float(it["x2"])) / 2
            b = box(xc)
            ys = sorted([it["y1"], it["y2"]], key=float)
            b["q1"], b["q3"] = ys
            b["lines"]["box"] = it["line"]
            b["box_x"] = (it["x1"], it["x2"])
            continue
        if it["type"] != "plot":
            continue
        o, rows = it["opts"], it["rows"]
        if "dotted" in o:
            b = box(rows[0][0])
            ys = sorted(rows, key=lambda r: float(r[1]))
            b["lower_whisker"], b["upper_whisker"] = ys[0][1], ys[-1][1]
            b["lines"]["lower_whisker"], b["lines"]["upper_whisker"] = ys[0][2], ys[-1][2]
        elif "line width=1.0pt" in o:
            xc = (float(rows[0][0]) + float(rows[-1][0])) / 2
            b = box(xc)
            assert rows[0][1] == rows[-1][1]
            b["median"] = rows[0][1]
            b["lines"]["median"] = rows[0][2]
        elif "mark=" in o and "mark size" in o:
            b = box(rows[0][0])
            b.setdefault("outliers", []).extend(r[1] for r in rows)
            b["lines"].setdefault("outliers", []).extend(r[2] for r in rows)
        elif "mark=" in o:
            assert len(rows) == 1
            b = box(rows[0][0])
            b["mean"] = rows[0][1]
            b["lines"]["mean"] = rows[0][2]
        else:
            # whisker cap: horizontal segment at a whisker end
            xc = (float(rows[0][0]) + float(rows[-1][0])) / 2
            b = box(xc)
            b.setdefault("caps", []).append(rows[0][1])
    for b in boxes.values():
        b["source_line"] = b["lines"].get("median")
    return boxes


def extract_tables(src, tables):
    regression, bootstrap = [], []
    for t in tables:
        if t["label"] not in REGRESSION_TABLES and t["label"] not in BOOTSTRAP_TABLES:
            continue
        body = src.text[t["start"]:t["end"]]
        ts = src.text.index("\\begin{tabular}", t["start"])
        te = src.text.index("\\end{tabular}", ts)
        spec_end = balanced(src.text, src.text.index("{", ts + len("\\begin{tabular}")), "{", "}")
        rows = []
        pos = spec_end
        for chunk in src.text[spec_end:te].split("\\\\"):
            end_off = pos + len(chunk)  # offset of the row's terminating \\
            pos = end_off + 2
            cells = [c.strip() for c in chunk.replace("\\hline", "").split("&")]
            if any(cells):
                rows.append((cells, src.line_of(end_off)))
        header = [algo_of(c) for c in rows[0][0][1:]]
        name = "Table %s" % t["number"]
        if t["label"] in REGRESSION_TABLES:
            experiment, kind, what = REGRESSION_TABLES[t["label"]]
            vals = {}
            for cells, line in rows[1:]:
                key = {"slope": "slope", "intercept": "intercept", "r2": "r2"}[cells[0].lower()]
                vals[key] = (cells[1:], line)
            for j, alg in enumerate(header):
                regression.append({
                    "table": name, "label": t["label"], "experiment": experiment, "algorithm": alg,
                    "kind": kind, "regressed": what,
                    "slope": vals["slope"][0][j], "intercept": vals["intercept"][0][j], "r2": vals["r2"][0][j],
                    "slope_line": vals["slope"][1], "intercept_line": vals["intercept"][1],
                    "r2_line": vals["r2"][1], "source_line": vals["slope"][1],
                })
        else:
            metric = BOOTSTRAP_TABLES[t["label"]]
            for cells, line in rows[1:]:
                a = algo_of(cells[0])
                for j, b in enumerate(header):
                    bootstrap.append({
                        "table": name, "label": t["label"], "experiment": "perfect", "metric": metric,
                        "algorithm_a": a, "algorithm_b": b, "value": int(cells[j + 1]),
                        "same_distribution": cells[j + 1] == "1", "source_line": line,
                    })
    return regression, bootstrap


# --------------------------------------------------------------------------
# Cross-checks
# --------------------------------------------------------------------------

def cross_checks(success, length, regression, bootstrap):
    results = []

    def check(name, ok, detail):
        results.append((ok, name, detail))

    def bars(exp, level=None):
        return [s for s in success if s["experiment"] == exp and (level is None or s["level"] == level)]

    # 1. perfect localisation success numbers from the reference / text
    ref = {"com": 61.5, "com1": 88.5, "bug2": 89.0, "alg1": 88.0, "alg2": 95.0}
    got = {s["algorithm"]: float(s["success_percent"]) for s in bars("perfect")}
    ok = all(abs(got.get(a, -1) - v) < 1e-9 for a, v in ref.items()) and got.get("wf", 100) < 10
    check("perfect success = Com 61.5, Com1 88.5, Bug2 89, Alg1 88, Alg2 95, WF small", ok,
          ", ".join("%s %g" % (a, got[a]) for a in ["wf", "com", "com1", "bug2", "alg1", "alg2"] if a in got))

    # 2. perfect: multiples of 1/200 (200 environments)
    ok = all(abs(float(s["success_percent"]) * 2 - round(float(s["success_percent"]) * 2)) < 1e-9
             for s in bars("perfect"))
    check("perfect success are k/200 (200 environments)", ok,
          ", ".join("%s=%d/200" % (s["algorithm"], round(float(s["success_percent"]) * 2)) for s in bars("perfect")))

    # 3. odometry sigma>0: multiples of 1/209
    od = [s for s in bars("odometry") if s["level"] > 0]
    worst = max(abs(float(s["success_percent"]) * 2.09 - round(float(s["success_percent"]) * 2.09)) for s in od)
    check("odometry sigma>0 success are k/209 (209 environments)", worst < 1e-9,
          "max |100*k/209 residual| in k = %.2e; k = %s" % (
              worst, ", ".join("%s@%g=%d" % (s["algorithm"], s["level"], round(float(s["success_percent"]) * 2.09)) for s in od)))
    # 4. odometry sigma=0 column equals the perfect run
    od0 = {s["algorithm"]: s["success_percent"] for s in bars("odometry", 0.0)}
    pf = {s["algorithm"]: s["success_percent"] for s in bars("perfect")}
    ok = all(float(od0[a]) == float(pf[a]) for a in od0) and len(od0) == 5
    check("odometry sigma=0 column equals the perfect-localisation bars (n=200)", ok,
          ", ".join("%s %s" % (a, od0[a]) for a in od0))

    # 5. FP/FN/DT integer percentages
    for exp in ("false_positive", "false_negative", "distance_noise"):
        b = bars(exp)
        ok = all(re.fullmatch(r"\d+", s["success_percent"]) for s in b)
        check("%s success are integer percentages (100 environments)" % exp, ok, "%d bars" % len(b))

    # 6. perfect box plot: medians and means from the reference
    bx = {b["algorithm"]: b for b in length if b["experiment"] == "perfect"}
    med_ref = {"com": 1.47, "alg2": 1.60}
    mean_ref = {"com": 2.49, "com1": 2.31, "bug2": 2.82, "alg1": 2.96, "alg2": 2.23}
    ok = all(round(float(bx[a]["median"]), 2) == v for a, v in med_ref.items())
    check("perfect box medians Com 1.47, Alg2 1.60", ok,
          ", ".join("%s %.4f" % (a, float(bx[a]["median"])) for a in bx))
    ok = all(round(float(bx[a]["mean"]), 2) == v for a, v in mean_ref.items())
    check("perfect box means Com 2.49, Com1 2.31, Bug2 2.82, Alg1 2.96, Alg2 2.23", ok,
          ", ".join("%s %.4f" % (a, float(bx[a]["mean"])) for a in bx))
    check("Com lower whisker 0.39 (docs/as-run.md section 8)", round(float(bx["com"]["lower_whisker"]), 2) == 0.39,
          "Com lower whisker %s" % bx["com"]["lower_whisker"])

    # 7. box-plot consistency
    bad = []
    for a, b in bx.items():
        lw, q1, med, q3, uw = (float(b[k]) for k in ("lower_whisker", "q1", "median", "q3", "upper_whisker"))
        if not (lw <= q1 <= med <= q3 <= uw):
            bad.append("%s order" % a)
        caps = sorted(float(c) for c in b.get("caps", []))
        if caps != sorted([lw, uw]):
            bad.append("%s caps %s" % (a, caps))
        iqr = q3 - q1
        if lw < q1 - 1.5 * iqr - 1e-9 or uw > q3 + 1.5 * iqr + 1e-9:
            bad.append("%s whisker outside 1.5 IQR fence" % a)
        for o in b.get("outliers", []):
            if lw <= float(o) <= uw:
                bad.append("%s outlier %s inside whiskers" % (a, o))
        bx0 = [float(v) for v in b["box_x"]]
        if abs((bx0[0] + bx0[1]) / 2 - round((bx0[0] + bx0[1]) / 2)) > 1e-9:
            bad.append("%s box not centred on tick" % a)
    check("box plots: lower_whisker <= q1 <= median <= q3 <= upper_whisker, whisker caps at the whisker ends, "
          "whiskers inside the Tukey 1.5*IQR fences, outliers outside the whiskers", not bad, "; ".join(bad) or "all boxes")

    # 8. bootstrap matrices symmetric with ones on the diagonal
    bad = []
    for metric in ("trajectory_length", "success_rate"):
        m = {(e["algorithm_a"], e["algorithm_b"]): e["value"] for e in bootstrap if e["metric"] == metric}
        for (a, b), v in m.items():
            if m[(b, a)] != v:
                bad.append("%s %s/%s asymmetric" % (metric, a, b))
            if a == b and v != 1:
                bad.append("%s diag %s" % (metric, a))
    check("bootstrap tables symmetric with 1 on the diagonal", not bad, "; ".join(bad) or "both tables")

    # 9. informational: App. C 'logistic' rows vs an OLS line through the success fractions.
    # x scalings tried: odometry sigma (m/tick); FP paper level / 0.005 (= 0, 0.2, ..., 1.0);
    # FN p / 10 (= 0, 0.02, ..., 0.1, which is what reproduces the published slopes); DT sigma (m).
    info = []
    xscale = {"odometry": lambda lv: lv,
              "false_positive": lambda lv: lv / 0.0025,
              "false_negative": lambda lv: lv / 10.0,
              "distance_noise": lambda lv: lv}
    for exp in ("odometry", "false_positive", "false_negative", "distance_noise"):
        for alg in sorted({s["algorithm"] for s in bars(exp)}):
            pts = sorted((s["level"], float(s["success_percent"]) / 100) for s in bars(exp) if s["algorithm"] == alg)
            xs = [xscale[exp](p[0]) for p in pts]
            ys = [p[1] for p in pts]
            n = len(xs)
            mx, my = sum(xs) / n, sum(ys) / n
            sxx = sum((x - mx) ** 2 for x in xs)
            slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
            icpt = my - slope * mx
            pub = [r for r in regression if r["experiment"] == exp and r["algorithm"] == alg and r["kind"] == "logistic"]
            if pub:
                info.append("%s/%s: OLS slope %.4f intercept %.4f; published %s / %s"
                            % (exp, alg, slope, icpt, pub[0]["slope"], pub[0]["intercept"]))
    return results, info


# --------------------------------------------------------------------------
# TOML output
# --------------------------------------------------------------------------

def tfloat(s):
    """A TeX number string as a TOML float literal, digits preserved."""
    s = s.strip()
    float(s)
    if re.fullmatch(r"[-+]?\d+", s):
        return s + ".0"
    if s.startswith("."):
        return "0" + s
    if s.startswith("-."):
        return "-0" + s[1:]
    return s


def tnum(v):
    r = repr(float(v))
    return r if ("." in r or "e" in r) else r + ".0"


def tstr(s):
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def write_toml(path, tex_path, src, envs, figure_rows, success, length, regression, bootstrap, notes, checks, info):
    L = []
    w = L.append
    w("# paper_figures.toml -- numbers published in McGuire, de Croon & Tuyls,")
    w('# "A Comparative Study of Bug Algorithms for Robot Navigation" (RAS 2019),')
    w("# extracted from the inline pgfplots/matlab2tikz data and tables of")
    w("#   %s" % tex_path)
    w("# by extract_paper_figures.py (same folder). Regenerate with")
    w("#   python3 crates/bugnav-report/data/extract_paper_figures.py PAPER.tex")
    w("# Do not edit by hand: edit the script instead.")
    w("#")
    w("# Conventions")
    w("# * figure: 'Fig. N<letter>' where N counts the figure/figure* environments of the")
    w("#   TeX in order (= LaTeX numbering) and the letter counts \\subfloat[...] inside it.")
    w("#   label: the figure's \\label (stable key). Tables likewise ('Table C.n': elsarticle's")
    w("#   \\appendix prefixes the section letter but does not reset the table counter, so")
    w("#   the first appendix table is C.2; use the label as the key).")
    w("# * All numbers are copied digit-for-digit from the TeX; integers get '.0' only.")
    w("# * source_line: 1-based line in the .tex of the number (success bar row; for a box")
    w("#   the median line, the other statistics' lines are in the comment above the entry).")
    w("# * level (bugnav units): perfect 0.0; odometry = odometry_sigma in m per tick")
    w("#   (0.05..0.20; the 0.0 column of the odometry figure is the perfect-localisation run);")
    w("#   false_positive = per-tick probability AS THE CODE RAN IT (0.0005..0.0025): the paper's")
    w("#   legends read p=0.005..0.025, i.e. 10x the code value, so level = paper_level / 10;")
    w("#   false_negative = probability 0..1; distance_noise = sigma in m (0..5).")
    w("#   paper_level: the level in the paper's own units as printed in the legend (except the")
    w("#   FN legend typo 'p=0.10', corrected to 1.0 -- the raw text is kept in legend).")
    w("# * Extra informative keys (safe to ignore): paper_level, tick_label (the x tick the bar/")
    w("#   box sits on), x (bar position), legend (raw \\addlegendentry), legend_line,")
    w("#   outliers (grey dots), regressed, *_line.")
    w("#")
    w("# Figures of the paper (environment order) and what they contain")
    fr_by_start = {fr["fig"]["start"]: fr for fr in figure_rows}
    for e in envs:
        if e["kind"] != "figure":
            continue
        fr = fr_by_start[e["start"]]
        desc = []
        if fr["bars"]:
            desc.append("%d success bars" % fr["bars"])
        if fr["boxes"]:
            desc.append("%d length boxes" % fr["boxes"])
        for s in (fr["missing"] if (fr["bars"] or fr["boxes"]) else []):
            desc.append("(%s) '%s' UNAVAILABLE: empty \\input/\\include, no data in the TeX" % (s["letter"], s["caption"]))
        if not fr["bars"] and not fr["boxes"]:
            desc = ["no numeric data (illustration / example trajectories; image or \\input not in the TeX)"]
        w("#   Fig. %-4s lines %4d-%4d  %-34s %s" % (e["number"], e["line_start"], e["line_end"],
                                                   e["label"] or "-", "; ".join(desc)))
    w("#")
    w("# UNAVAILABLE (not in the TeX, so not recorded): the normalised-trajectory-length box plots")
    w("#   of the odometry (Fig. 14b), FP (Fig. 16a), FN (Fig. 16c) and distance-noise (Fig. 18a)")
    w("#   experiments -- each is an empty \\input{ }. Only Fig. 12b has box-plot data.")
    w("#")
    w("# Caveats found while extracting")
    w("# * Fig. 16 caption says '(a&b) trajectory length and (c&d) percentage', but the subfloats")
    w("#   are a = length (FP), b = success (FP), c = length (FN), d = success (FN); the text")
    w("#   ('p(FP) in (a&b), p(FN) in (c&d)') agrees with the subfloat order used here.")
    for n in notes:
        for k, chunk in enumerate(wrap(n, 86)):
            w(("# * " if k == 0 else "#   ") + chunk)
    w("# * The FP/FN/DT figures plot only Alg1/Alg2 (FP, FN) and Com1/Alg2 (DT). The DT caption")
    w("#   says 'Alg2 and IBug'; the tick label is Com1 (authors' i_bug controller) -> com1.")
    w("# * The DT text claims Com1 drops to ~60 % at sigma = 6 m; the plotted data stop at")
    w("#   sigma = 5 m (Com1 62 %).")
    w("# * Fig. 12b outliers: only WF has grey outlier dots in the TeX. matlab2tikz drops points")
    w("#   outside the axis range (ymax = 8), so values > 8 are missing and the outlier lists are")
    w("#   not complete. The means include all runs (they are computed before plotting).")
    w("# * The reference notes Fig. 12b does not match the committed pipeline (temp.mat): treat")
    w("#   the length statistics as a loose target.")
    w("# * App. C text swaps the table references (e.g. bootstrap 'trajectory' table said to come")
    w("#   from Fig. 12a); entries follow each table's own caption.")
    w("# * App. C 'logistic' rows are reproduced by an OLS line through the success fractions")
    w("#   (docs/as-run.md section 9); slopes are per unit of the x the authors used (odometry sigma in")
    w("#   m/tick; FP x = 0, 0.2, ..., 1.0 -- NOT the per-tick level; FN x = p/10 = 0..0.1; DT")
    w("#   sigma in m). Convert before comparing with bugnav's fits (see the informational block).")
    w("#")
    w("# Cross-checks (run by the script; it fails if one does not hold)")
    for ok, name, detail in checks:
        w("#   [%s] %s" % ("ok" if ok else "FAIL", name))
        for chunk in wrap(detail, 84):
            w("#          " + chunk)
    w("# Informational: App. C 'logistic' rows vs an OLS line through the plotted success")
    w("#   fractions, x = odometry sigma (m/tick); FP level/0.0025 (= 0,0.2,..,1.0);")
    w("#   FN p/10 (= 0..0.1); DT sigma (m). Slopes agree to ~1 %; FP/FN/DT intercepts are")
    w("#   ~0.009 above the OLS ones (cause unknown).")
    for i in info:
        for k, chunk in enumerate(wrap(i, 86)):
            w("#   " + ("" if k == 0 else "  ") + chunk)
    w("")

    w("# ---------------------------------------------------------------- success bars")
    for s in success:
        w("[[success]]")
        w("figure = %s" % tstr(s["figure"]))
        w("label = %s" % tstr(s["label"]))
        w("experiment = %s" % tstr(s["experiment"]))
        w("algorithm = %s" % tstr(s["algorithm"]))
        w("level = %s" % tnum(s["level"]))
        if s["experiment"] != "perfect":
            w("paper_level = %s" % tnum(s["paper_level"]))
        w("success_percent = %s" % tfloat(s["success_percent"]))
        w("source_line = %d" % s["source_line"])
        w("tick_label = %s" % tstr(s["tick_label"]))
        w("x = %s" % tfloat(s["x"]))
        if s["legend"] is not None:
            w("legend = %s" % tstr(s["legend"]))
            w("legend_line = %d" % s["legend_line"])
        w("")

    w("# ---------------------------------------------------------------- length boxes")
    w("# Box plot of trajectory length / A* length (all runs, failures included); aboxplot.m")
    w("# statistics: median, Tukey hinges q1/q3, whiskers = most extreme point inside 1.5*IQR.")
    for b in length:
        ln = b["lines"]
        w("# %s %s: whiskers lines %d/%d, box (q1,q3) line %d, median line %d, mean line %d%s" % (
            b["figure"], b["tick_label"], ln["lower_whisker"], ln["upper_whisker"], ln["box"], ln["median"], ln["mean"],
            (", outliers lines %d-%d" % (min(ln["outliers"]), max(ln["outliers"]))) if "outliers" in ln else ""))
        w("[[length]]")
        w("figure = %s" % tstr(b["figure"]))
        w("label = %s" % tstr(b["label"]))
        w("experiment = %s" % tstr(b["experiment"]))
        w("algorithm = %s" % tstr(b["algorithm"]))
        w("level = %s" % tnum(b["level"]))
        for k in ("median", "q1", "q3", "lower_whisker", "upper_whisker", "mean"):
            if k in b:
                w("%s = %s" % (k, tfloat(b[k])))
        w("source_line = %d" % b["source_line"])
        w("tick_label = %s" % tstr(b["tick_label"]))
        if "outliers" in b:
            w("outliers = [%s]" % ", ".join(tfloat(o) for o in b["outliers"]))
        w("")

    w("# ---------------------------------------------------------------- App. C regressions")
    w("# kind = 'linear': normalised trajectory length vs level; 'logistic': success vs level")
    w("# (as the paper names them; see the caveat above). r2 is a pseudo-R2 for 'logistic'.")
    for r in regression:
        w("[[regression]]")
        for k in ("table", "label", "experiment", "algorithm", "kind", "regressed"):
            w("%s = %s" % (k, tstr(r[k])))
        for k in ("slope", "intercept", "r2"):
            w("%s = %s" % (k, tfloat(r[k])))
        w("source_line = %d" % r["source_line"])
        w("slope_line = %d" % r["slope_line"])
        w("intercept_line = %d" % r["intercept_line"])
        w("r2_line = %d" % r["r2_line"])
        w("")

    w("# ---------------------------------------------------------------- App. C bootstrap")
    w("# Pairwise bootstrap tests on the perfect-localisation data (sample size 10000);")
    w("# value 1 = null hypothesis 'same distribution' holds, 0 = rejected. One entry per cell")
    w("# (row algorithm_a, column algorithm_b), diagonal included.")
    for b in bootstrap:
        w("[[bootstrap]]")
        for k in ("table", "label", "experiment", "metric", "algorithm_a", "algorithm_b"):
            w("%s = %s" % (k, tstr(b[k])))
        w("value = %d" % b["value"])
        w("same_distribution = %s" % ("true" if b["same_distribution"] else "false"))
        w("source_line = %d" % b["source_line"])
        w("")

    with open(path, "w", encoding="utf-8") as fh:
        fh.write("\n".join(L).rstrip("\n") + "\n")


def wrap(s, width):
    words, lines, cur = s.split(" "), [], ""
    for wd in words:
        if cur and len(cur) + 1 + len(wd) > width:
            lines.append(cur)
            cur = wd
        else:
            cur = (cur + " " + wd) if cur else wd
    if cur:
        lines.append(cur)
    return lines


def verify_source_lines(src, success, length, regression, bootstrap):
    """Every recorded number must literally appear on its source_line."""
    raw = src.raw_lines
    for s in success:
        assert s["success_percent"] in raw[s["source_line"] - 1], s
    for b in length:
        for k in ("median", "q1", "q3", "lower_whisker", "upper_whisker", "mean"):
            ln = b["lines"]["box"] if k in ("q1", "q3") else b["lines"][k]
            assert b[k] in raw[ln - 1], (k, b)
    for r in regression:
        for k in ("slope", "intercept", "r2"):
            assert r[k] in raw[r[k + "_line"] - 1], (k, r)
    for e in bootstrap:
        assert e["algorithm_a"] in raw[e["source_line"] - 1].lower(), e


def main():
    if len(sys.argv) < 2:
        sys.exit("usage: extract_paper_figures.py path/to/paper.tex [path/to/output.toml]")
    tex = sys.argv[1]
    out = sys.argv[2] if len(sys.argv) > 2 else DEFAULT_OUT
    src = Source(tex)
    envs, figure_rows, success, length, regression, bootstrap, notes = extract(src)
    verify_source_lines(src, success, length, regression, bootstrap)
    checks, info = cross_checks(success, length, regression, bootstrap)
    write_toml(out, os.path.basename(tex), src, envs, figure_rows, success, length, regression, bootstrap, notes, checks, info)
    print("wrote %s: %d success bars, %d length boxes, %d regression rows, %d bootstrap cells"
          % (out, len(success), len(length), len(regression), len(bootstrap)))
    for ok, name, detail in checks:
        print("[%s] %s -- %s" % ("ok" if ok else "FAIL", name, detail))
    for i in info:
        print("info: " + i)
    if not all(ok for ok, _, _ in checks):
        sys.exit(1)


if __name__ == "__main__":
    main()
