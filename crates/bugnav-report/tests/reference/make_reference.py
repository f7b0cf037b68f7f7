#!/usr/bin/env python3
"""Reference values for the statistics of ``bugnav-report``.

This script is an *independent* (Python) implementation of the statistics that
the Rust crate ``crates/bugnav-report`` computes.  It

  (a) generates fixed datasets deterministically (literal lists or
      ``numpy.random.default_rng(SEED)`` with fixed seeds) and writes them to
      ``datasets.json``;
  (b) re-reads ``datasets.json`` (so the values used are exactly the ones the
      Rust tests see after JSON round-tripping) and writes the expected results
      to ``expected.json``.

Run:  ``python3 make_reference.py``  (from any directory; the files are written
next to this script).  Re-running reproduces both files byte for byte, given
the same numpy / scipy / statsmodels versions (recorded in
``expected.json["versions"]``).

Statistics and which library computes them
------------------------------------------

wilson
    95 % Wilson score interval for the proportion ``successes / n``:
    ``statsmodels.stats.proportion.proportion_confint(k, n, alpha=0.05,
    method="wilson")``  (z = ``scipy.stats.norm.ppf(0.975)``).  Cross-checked
    against the closed-form Wilson formula written out below.

boxplot  (the paper authors' MATLAB convention, "Tukey hinges"; plain numpy,
    there is no library for this exact convention)
    * ``median``: usual median (mean of the two middle values for even n);
    * ``q1``: median of all values <= median; ``q3``: median of all values
      >= median (for odd n the median itself belongs to both halves; values
      tied with the median all belong to the half(s) they satisfy);
    * IQR = q3 - q1;
    * ``lower_whisker``: smallest data value >= q1 - 1.5*IQR;
      ``upper_whisker``: largest data value <= q3 + 1.5*IQR;
    * ``outliers``: all values < lower_whisker or > upper_whisker, sorted
      ascending, duplicates kept;
    * ``mean``: arithmetic mean (``numpy.mean``).
    A hand-computed example is asserted in ``self_check_boxplot``.

ols
    ``statsmodels.api.OLS(y, sm.add_constant(x)).fit()``; slope = params[1],
    intercept = params[0], r2 = rsquared.  Cross-checked against
    ``numpy.linalg.lstsq``.

logistic
    ``statsmodels.api.Logit(y, sm.add_constant(x)).fit(disp=0)`` (plain MLE,
    no penalty); slope = params[1], intercept = params[0], llf, llnull and
    mcfadden_r2 = prsquared = 1 - llf/llnull.  Convergence is asserted
    (``mle_retvals["converged"]``), datasets are asserted not to be
    (quasi-)separable, and the fit is cross-checked against a direct
    ``scipy.optimize.minimize`` of the negative log-likelihood and the
    closed-form null log-likelihood.

bootstrap_mean / bootstrap_success
    Two-sample bootstrap test of the difference in means (numpy only).
    observed d = mean(a) - mean(b).  Under H0 both samples come from one
    distribution: the samples are pooled and each resample draws len(a) and
    len(b) values with replacement from the pool, giving
    d* = mean(a*) - mean(b*).  Two-sided p-value:
        p = (1 + #{ |d*| >= |d| }) / (1 + B),   B = 200 000 resamples.
    The comparison is made tolerant to floating-point noise:
    ``|d*| >= |d| - 1e-12`` (this matters for 0/1 data, where d* takes
    lattice values and many resamples tie with |d| exactly in exact
    arithmetic but may differ by one ulp in floating point).
    Resampling uses ``numpy.random.default_rng`` with a fixed seed per dataset
    and is vectorised in chunks of 10 000 resamples.  The Monte-Carlo standard
    error of p is about sqrt(p(1-p)/B) <= 0.0012.
"""

import json
import math
import os

import numpy as np
import scipy
import scipy.optimize
import scipy.stats
import statsmodels
import statsmodels.api as sm
from statsmodels.stats.proportion import proportion_confint

HERE = os.path.dirname(os.path.abspath(__file__))
DATASETS_PATH = os.path.join(HERE, "datasets.json")
EXPECTED_PATH = os.path.join(HERE, "expected.json")

BOOT_B = 200_000
BOOT_CHUNK = 10_000
BOOT_EPS = 1e-12


def flist(a):
    """numpy array -> list of Python floats (repr is full precision in JSON)."""
    return [float(v) for v in np.asarray(a, dtype=float)]


def ilist(a):
    return [int(v) for v in np.asarray(a)]


# --------------------------------------------------------------------------
# (a) datasets
# --------------------------------------------------------------------------

def make_datasets():
    ds = {}

    # ---- Wilson: (successes, n) ----------------------------------------
    wilson_cases = [
        (0, 10), (3, 10), (10, 10), (0, 1), (1, 1), (5, 10),
        (106, 209), (123, 200), (1, 1000), (999, 1000), (7, 13), (50, 100),
    ]
    ds["wilson"] = [{"successes": k, "n": n} for k, n in wilson_cases]

    # ---- Box plot ------------------------------------------------------
    box = []
    # 0: hand-computed example (also the self-check): values exactly on both
    #    fences (-1 and 7 are whiskers) and one outlier on each side.
    box.append([3.0, -1.0, 8.0, 2.0, 4.0, -1.5, 7.0, 2.0, 4.0])
    # 1: length 1
    box.append([5.0])
    # 2: length 2
    box.append([3.0, 1.0])
    # 3: length 3
    box.append([3.0, 1.0, 2.0])
    # 4: length 4 (even, distinct)
    box.append([4.0, 1.0, 3.0, 2.0])
    # 5: even length with ties at the median
    box.append([6.0, 3.0, 1.0, 3.0, 5.0, 2.0, 3.0, 4.0])
    # 6: odd length with many ties (and ties at the median)
    box.append([2.0, 2.0, 1.0, 2.0, 3.0, 3.0, 2.0, 4.0, 2.0, 9.0, 2.0])
    # 7: all identical (IQR = 0)
    box.append([2.5, 2.5, 2.5, 2.5])
    # 8: clear outliers on both sides (normal bulk + extremes), even length
    rng = np.random.default_rng(1001)
    bulk = rng.normal(10.0, 1.0, size=30)
    v = np.concatenate([bulk, [-5.0, -3.0, 25.0, 30.0, 30.0, 22.0]])
    rng.shuffle(v)
    box.append(flist(v))
    # 9: skewed sample like normalised path lengths: 1 + lognormal, n = 200
    rng = np.random.default_rng(1002)
    box.append(flist(1.0 + rng.lognormal(mean=-1.5, sigma=0.8, size=200)))
    # 10: odd length skewed sample, n = 151
    rng = np.random.default_rng(1003)
    box.append(flist(1.0 + rng.lognormal(mean=-2.0, sigma=1.0, size=151)))
    # 11: path lengths mixed with failure-like large numbers (penalty 1000)
    rng = np.random.default_rng(1004)
    v = np.concatenate([1.0 + rng.lognormal(mean=-1.0, sigma=0.5, size=41),
                        np.full(6, 1000.0), [250.0]])
    rng.shuffle(v)
    box.append(flist(v))
    # 12: integer-valued counts (e.g. numbers of failures), with ties
    rng = np.random.default_rng(1005)
    box.append(flist(rng.poisson(3.0, size=57)))
    ds["boxplot"] = [{"values": b} for b in box]

    # ---- OLS -----------------------------------------------------------
    ols = []
    # 0: noisy line, n = 50
    rng = np.random.default_rng(2001)
    x = rng.uniform(0.0, 10.0, size=50)
    y = 2.0 + 0.5 * x + rng.normal(0.0, 1.0, size=50)
    ols.append((flist(x), flist(y)))
    # 1: 5 distinct x levels (0, 0.05, 0.1, 0.15, 0.2), 40 y per level
    rng = np.random.default_rng(2002)
    levels = [0.0, 0.05, 0.1, 0.15, 0.2]
    x = np.repeat(levels, 40)
    y = 1.0 + rng.lognormal(mean=-1.6, sigma=0.5, size=x.size) + 1.5 * x
    ols.append((flist(x), flist(y)))
    # 2: perfect line (R^2 = 1): y = 3 - 2 x
    x = [float(i) for i in range(10)]
    y = [3.0 - 2.0 * xi for xi in x]
    ols.append((x, y))
    # 3: few points, weak negative relation (literal)
    ols.append(([1.0, 2.0, 3.0, 4.0, 5.0, 6.0], [2.1, 3.9, 2.7, 2.0, 2.4, 1.1]))
    ds["ols"] = [{"x": x, "y": y} for x, y in ols]

    # ---- Logistic ------------------------------------------------------
    logi = []
    # 0: success vs noise level, 6 levels x 100 trials, true logit = 3 - 12 x
    rng = np.random.default_rng(3001)
    levels = [0.0, 0.05, 0.1, 0.15, 0.2, 0.25]
    x = np.repeat(levels, 100)
    p = 1.0 / (1.0 + np.exp(-(3.0 - 12.0 * x)))
    y = (rng.uniform(size=x.size) < p).astype(int)
    logi.append((flist(x), ilist(y)))
    # 1: few points (n = 30), continuous x, true logit = 0.5 + 1.5 x
    rng = np.random.default_rng(3002)
    x = rng.normal(0.0, 1.0, size=30)
    p = 1.0 / (1.0 + np.exp(-(0.5 + 1.5 * x)))
    y = (rng.uniform(size=x.size) < p).astype(int)
    logi.append((flist(x), ilist(y)))
    # 2: n = 200, x uniform on [0, 1], true logit = -1 + 2 x
    rng = np.random.default_rng(3003)
    x = rng.uniform(0.0, 1.0, size=200)
    p = 1.0 / (1.0 + np.exp(-(-1.0 + 2.0 * x)))
    y = (rng.uniform(size=x.size) < p).astype(int)
    logi.append((flist(x), ilist(y)))
    # 3: increasing success with x, 4 integer levels x 25 trials, rare successes
    rng = np.random.default_rng(3004)
    x = np.repeat([1.0, 2.0, 3.0, 4.0], 25)
    p = 1.0 / (1.0 + np.exp(-(-3.0 + 0.6 * x)))
    y = (rng.uniform(size=x.size) < p).astype(int)
    logi.append((flist(x), ilist(y)))
    ds["logistic"] = [{"x": x, "y": y} for x, y in logi]

    # ---- Bootstrap, float samples --------------------------------------
    bm = []
    # 0: equal distributions (p large)
    # (seed chosen among 4005..4011 so that the sample difference is small)
    rng = np.random.default_rng(4006)
    bm.append((rng.normal(0.0, 1.0, 60), rng.normal(0.0, 1.0, 60)))
    # 1: clearly different (p ~ 0)
    rng = np.random.default_rng(4002)
    bm.append((rng.normal(0.0, 1.0, 50), rng.normal(1.5, 1.0, 50)))
    # 2: moderately different (p in 0.01 .. 0.2)
    rng = np.random.default_rng(4003)
    bm.append((rng.normal(0.0, 1.0, 50), rng.normal(0.4, 1.0, 50)))
    # 3: unequal sizes (80 vs 120), skewed path-length-like values
    rng = np.random.default_rng(4004)
    bm.append((1.0 + rng.lognormal(-1.5, 0.8, 80),
               1.0 + rng.lognormal(-1.3, 0.8, 120)))
    ds["bootstrap_mean"] = [{"a": flist(a), "b": flist(b)} for a, b in bm]

    # ---- Bootstrap, 0/1 success samples --------------------------------
    bs = []
    rng = np.random.default_rng(5001)
    for (ka, na), (kb, nb) in [((61, 100), (88, 100)),
                               ((95, 100), (93, 100)),
                               ((50, 100), (55, 100)),
                               ((30, 60), (45, 75))]:
        a = np.array([1] * ka + [0] * (na - ka))
        b = np.array([1] * kb + [0] * (nb - kb))
        rng.shuffle(a)
        rng.shuffle(b)
        bs.append((ilist(a), ilist(b)))
    ds["bootstrap_success"] = [{"a": a, "b": b} for a, b in bs]
    return ds


# --------------------------------------------------------------------------
# (b) statistics
# --------------------------------------------------------------------------

def median_sorted(s):
    """Median of an already sorted 1-D array (mean of the 2 middle values)."""
    n = s.size
    assert n > 0
    m = n // 2
    if n % 2 == 1:
        return float(s[m])
    return float((s[m - 1] + s[m]) / 2.0)


def boxplot(values):
    v = np.asarray(values, dtype=float)
    s = np.sort(v)
    med = median_sorted(s)
    assert med == float(np.median(v))
    lower = s[s <= med]
    upper = s[s >= med]
    q1 = median_sorted(lower)
    q3 = median_sorted(upper)
    iqr = q3 - q1
    lo_fence = q1 - 1.5 * iqr
    hi_fence = q3 + 1.5 * iqr
    lw = float(s[s >= lo_fence].min())
    uw = float(s[s <= hi_fence].max())
    outliers = [float(x) for x in s if x < lw or x > uw]
    # sanity: fences are not within float noise of a data value unless exact
    for x in s:
        for f in (lo_fence, hi_fence):
            if x != f:
                assert abs(x - f) > 1e-9 * max(1.0, abs(f)), (x, f)
    return {
        "median": med,
        "q1": q1,
        "q3": q3,
        "lower_whisker": lw,
        "upper_whisker": uw,
        "outliers": outliers,
        "mean": float(np.mean(v)),
    }


def self_check_boxplot():
    # Hand computation for [-1.5, -1, 2, 2, 3, 4, 4, 7, 8] (n = 9):
    #   median = 3; values <= 3: [-1.5, -1, 2, 2, 3] -> q1 = 2;
    #   values >= 3: [3, 4, 4, 7, 8] -> q3 = 4; IQR = 2;
    #   fences -1 and 7 -> whiskers -1 and 7 (values exactly on the fence
    #   are inside); outliers -1.5 and 8; mean = 27.5 / 9.
    r = boxplot([3.0, -1.0, 8.0, 2.0, 4.0, -1.5, 7.0, 2.0, 4.0])
    assert r == {"median": 3.0, "q1": 2.0, "q3": 4.0, "lower_whisker": -1.0,
                 "upper_whisker": 7.0, "outliers": [-1.5, 8.0],
                 "mean": 27.5 / 9.0}, r
    # Even n with ties at the median: [1, 2, 3, 3, 3, 4, 5, 6]:
    #   median = 3; values <= 3: [1, 2, 3, 3, 3] -> q1 = 3;
    #   values >= 3: [3, 3, 3, 4, 5, 6] -> q3 = 3.5; IQR = 0.5;
    #   fences 2.25 and 4.25 -> whiskers 3 and 4; outliers [1, 2, 5, 6].
    r = boxplot([6.0, 3.0, 1.0, 3.0, 5.0, 2.0, 3.0, 4.0])
    assert (r["median"], r["q1"], r["q3"]) == (3.0, 3.0, 3.5), r
    assert (r["lower_whisker"], r["upper_whisker"]) == (3.0, 4.0), r
    assert r["outliers"] == [1.0, 2.0, 5.0, 6.0], r
    # n = 2: [1, 3] -> median 2, q1 = 1, q3 = 3, IQR 2, whiskers 1 and 3.
    r = boxplot([3.0, 1.0])
    assert (r["median"], r["q1"], r["q3"], r["lower_whisker"],
            r["upper_whisker"], r["outliers"]) == (2.0, 1.0, 3.0, 1.0, 3.0, []), r
    # n = 3: [1, 2, 3] -> median 2, q1 = median(1, 2) = 1.5, q3 = 2.5.
    r = boxplot([3.0, 1.0, 2.0])
    assert (r["median"], r["q1"], r["q3"]) == (2.0, 1.5, 2.5), r


def wilson(k, n):
    lo, hi = proportion_confint(k, n, alpha=0.05, method="wilson")
    lo, hi = float(lo), float(hi)
    # independent closed-form cross-check
    z = scipy.stats.norm.ppf(0.975)
    p = k / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z / denom * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    assert abs(lo - (centre - half)) < 1e-12, (k, n, lo, centre - half)
    assert abs(hi - (centre + half)) < 1e-12, (k, n, hi, centre + half)
    assert 0.0 <= lo + 1e-15 and hi <= 1.0 + 1e-15 and lo <= p <= hi
    return {"lo": lo, "hi": hi}


def ols(x, y):
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    X = sm.add_constant(x)
    res = sm.OLS(y, X).fit()
    intercept, slope = (float(v) for v in res.params)
    r2 = float(res.rsquared)
    # cross-check with numpy least squares
    beta, *_ = np.linalg.lstsq(np.column_stack([np.ones_like(x), x]), y,
                               rcond=None)
    assert np.allclose(beta, [intercept, slope], rtol=1e-10, atol=1e-12)
    resid = y - (beta[0] + beta[1] * x)
    r2_np = 1.0 - resid @ resid / np.sum((y - y.mean()) ** 2)
    assert abs(r2 - r2_np) < 1e-10, (r2, r2_np)
    return {"slope": slope, "intercept": intercept, "r2": r2}


def assert_not_separable(x, y):
    x = np.asarray(x, dtype=float)
    y = np.asarray(y)
    x1, x0 = x[y == 1], x[y == 0]
    assert x1.size > 0 and x0.size > 0
    # In 1-D, (quasi-)complete separation means some threshold c puts all
    # y = 1 on one side (>= c) and all y = 0 on the other (<= c).  Strict
    # overlap in both directions rules this out.
    assert x1.min() < x0.max() and x0.min() < x1.max(), "separable"


def logistic(x, y):
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    assert_not_separable(x, y)
    X = sm.add_constant(x)
    res = sm.Logit(y, X).fit(disp=0)
    assert res.mle_retvals["converged"], res.mle_retvals
    intercept, slope = (float(v) for v in res.params)
    llf, llnull = float(res.llf), float(res.llnull)
    prs = float(res.prsquared)
    assert abs(prs - (1.0 - llf / llnull)) < 1e-12
    # closed-form null log-likelihood
    n, k = y.size, y.sum()
    pbar = k / n
    llnull_cf = k * math.log(pbar) + (n - k) * math.log(1 - pbar)
    assert abs(llnull - llnull_cf) < 1e-9 * abs(llnull_cf), (llnull, llnull_cf)

    # independent MLE with scipy
    def nll(b):
        eta = b[0] + b[1] * x
        return float(np.sum(np.logaddexp(0.0, eta) - y * eta))

    def grad(b):
        eta = b[0] + b[1] * x
        r = scipy.special.expit(eta) - y
        return np.array([r.sum(), (r * x).sum()])

    opt = scipy.optimize.minimize(nll, np.zeros(2), jac=grad, method="BFGS",
                                  options={"gtol": 1e-10})
    assert np.allclose(opt.x, [intercept, slope], rtol=1e-5, atol=1e-6), \
        (opt.x, intercept, slope)
    assert abs(-opt.fun - llf) < 1e-8 * abs(llf)
    # gradient at the statsmodels solution is ~0
    assert np.max(np.abs(grad(np.array([intercept, slope])))) < 1e-6
    return {"slope": slope, "intercept": intercept, "llf": llf,
            "llnull": llnull, "mcfadden_r2": prs}


def bootstrap_diff_means(a, b, seed):
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    d = float(np.mean(a) - np.mean(b))
    pool = np.concatenate([a, b])
    na, nb, npool = a.size, b.size, pool.size
    rng = np.random.default_rng(seed)
    thr = abs(d) - BOOT_EPS
    count = 0
    done = 0
    while done < BOOT_B:
        c = min(BOOT_CHUNK, BOOT_B - done)
        ia = rng.integers(0, npool, size=(c, na))
        ib = rng.integers(0, npool, size=(c, nb))
        ds = pool[ia].mean(axis=1) - pool[ib].mean(axis=1)
        count += int(np.count_nonzero(np.abs(ds) >= thr))
        done += c
    assert done == BOOT_B
    p = (1 + count) / (1 + BOOT_B)
    return {"observed": d, "p_value": float(p)}


def compute_expected(ds):
    self_check_boxplot()
    ex = {}
    ex["wilson"] = [wilson(c["successes"], c["n"]) for c in ds["wilson"]]
    ex["boxplot"] = [boxplot(c["values"]) for c in ds["boxplot"]]
    ex["ols"] = [ols(c["x"], c["y"]) for c in ds["ols"]]
    ex["logistic"] = [logistic(c["x"], c["y"]) for c in ds["logistic"]]
    ex["bootstrap_mean"] = [
        bootstrap_diff_means(c["a"], c["b"], seed=6000 + i)
        for i, c in enumerate(ds["bootstrap_mean"])]
    ex["bootstrap_success"] = [
        bootstrap_diff_means(c["a"], c["b"], seed=7000 + i)
        for i, c in enumerate(ds["bootstrap_success"])]

    # dataset-design checks
    assert ex["ols"][2]["r2"] > 1 - 1e-12
    assert ex["bootstrap_mean"][0]["p_value"] > 0.3
    assert ex["bootstrap_mean"][1]["p_value"] < 1e-3
    assert 0.01 <= ex["bootstrap_mean"][2]["p_value"] <= 0.2, \
        ex["bootstrap_mean"][2]
    for c in ds["bootstrap_success"]:
        assert set(c["a"]) <= {0, 1} and set(c["b"]) <= {0, 1}

    ex["versions"] = {
        "python": ".".join(str(v) for v in __import__("sys").version_info[:3]),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "statsmodels": statsmodels.__version__,
    }
    return ex


def dump(obj, path):
    text = json.dumps(obj, indent=1, allow_nan=False) + "\n"
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def main():
    ds = make_datasets()
    dump(ds, DATASETS_PATH)
    with open(DATASETS_PATH, encoding="utf-8") as f:
        ds_loaded = json.load(f)
    assert ds_loaded == ds
    ex = compute_expected(ds_loaded)
    dump(ex, EXPECTED_PATH)
    print(f"wrote {DATASETS_PATH}\nwrote {EXPECTED_PATH}")


if __name__ == "__main__":
    main()
