"""Reads results folders' runs.csv and runs.parquet with pandas, polars and DuckDB, with
no options, and checks that every column has one type in all six readings: the type
that runs.parquet declares (read by pyarrow), one of int64, float64, bool, string.

Usage: python3 .ci/results_readers.py RESULTS_DIR...
"""

import csv
import math
import sys

import duckdb
import pandas as pd
import polars as pl
import pyarrow as pa
import pyarrow.parquet as pq


def arrow_kind(t):
    if pa.types.is_int64(t):
        return "int64"
    if pa.types.is_float64(t):
        return "float64"
    if pa.types.is_boolean(t):
        return "bool"
    if pa.types.is_string(t) or pa.types.is_large_string(t):
        return "string"
    return f"other:{t}"


def pandas_kinds(df):
    out = {}
    for name, dt in df.dtypes.items():
        if pd.api.types.is_bool_dtype(dt):
            k = "bool"
        elif pd.api.types.is_signed_integer_dtype(dt) and dt.itemsize == 8:
            k = "int64"
        elif pd.api.types.is_float_dtype(dt) and dt.itemsize == 8:
            k = "float64"
        elif pd.api.types.is_string_dtype(dt) or dt == object:
            k = "string"
        else:
            k = f"other:{dt}"
        out[name] = k
    return out


def polars_kinds(df):
    table = {pl.Int64: "int64", pl.Float64: "float64", pl.Boolean: "bool", pl.String: "string"}
    return {n: table.get(t, f"other:{t}") for n, t in df.schema.items()}


def duckdb_kinds(path):
    rel = duckdb.sql(f"SELECT * FROM '{path}'")
    table = {"BIGINT": "int64", "DOUBLE": "float64", "BOOLEAN": "bool", "VARCHAR": "string"}
    return {n: table.get(str(t), f"other:{t}") for n, t in zip(rel.columns, rel.types)}


def check(folder):
    csv_path, pq_path = f"{folder}/runs.csv", f"{folder}/runs.parquet"
    declared = {f.name: arrow_kind(f.type) for f in pq.read_schema(pq_path)}
    bad = {n: k for n, k in declared.items() if k.startswith("other")}
    assert not bad, f"{pq_path}: columns of unexpected types {bad}"
    readings = {
        "pandas csv": pandas_kinds(pd.read_csv(csv_path)),
        "pandas parquet": pandas_kinds(pd.read_parquet(pq_path)),
        "polars csv": polars_kinds(pl.read_csv(csv_path)),
        "polars parquet": polars_kinds(pl.read_parquet(pq_path)),
        "duckdb csv": duckdb_kinds(csv_path),
        "duckdb parquet": duckdb_kinds(pq_path),
    }
    problems = []
    for reader, kinds in readings.items():
        if list(kinds) != list(declared):
            problems.append(f"{reader}: columns {list(kinds)} instead of {list(declared)}")
            continue
        for name, kind in kinds.items():
            if kind != declared[name]:
                problems.append(f"{reader}: column {name} is {kind}, declared {declared[name]}")
    assert not problems, f"{folder}:\n  " + "\n  ".join(problems)

    # The types the results format promises, whatever the writer declared.
    for name in ["episode", "env_index", "trial", "ticks", "hits", "leaves", "reversals",
                 "contacts", "contact_ticks", "controller_seed", "noise_seed"]:
        assert declared[name] == "int64", (name, declared[name])
    for name in ["noise_axis", "study", "algorithm", "outcome"]:
        assert declared[name] == "string", (name, declared[name])
    for name in ["time_s", "noise_level", "odometry_sigma", "false_positive", "length_m"]:
        assert declared[name] == "float64", (name, declared[name])

    # Counts are signed: the smallest hits - leaves is the same number in every reader.
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    expected = min(int(r["hits"]) - int(r["leaves"]) for r in rows)
    got = {
        "pandas": int((pd.read_parquet(pq_path).eval("hits - leaves")).min()),
        "polars": pl.read_parquet(pq_path).select((pl.col("hits") - pl.col("leaves")).min()).item(),
        "duckdb": duckdb.sql(f"SELECT min(hits - leaves) FROM '{pq_path}'").fetchall()[0][0],
        "duckdb csv": duckdb.sql(f"SELECT min(hits - leaves) FROM '{csv_path}'").fetchall()[0][0],
    }
    assert all(v == expected for v in got.values()), (expected, got)

    # Every float field is written as a float, and time_s as tick / rate without noise.
    header = list(rows[0])
    floats = [n for n in header if declared[n] == "float64"]
    for r in rows:
        for n in floats:
            v = r[n]
            assert "." in v or v in ("NaN", "inf", "-inf"), f"{csv_path}: {n} = {v!r}"
        assert len(r["time_s"].split(".")[1]) <= 3, f"{csv_path}: time_s = {r['time_s']!r}"
        axis, level = r["noise_axis"], float(r["noise_level"])
        if axis == "none":
            assert level == 0.0, r
        elif "=" in axis:  # a combination: its label, and no single level
            assert math.isnan(level), r
            for part in axis.split("+"):
                name, value = part.split("=")
                assert float(r[name]) == float(value), r
        else:
            assert level == float(r[axis]), r
    axes = sorted({r["noise_axis"] for r in rows})
    print(f"{folder}: {len(rows)} rows x {len(header)} columns; pandas, polars and DuckDB agree "
          f"on every column's type in runs.csv and runs.parquet; noise_axis values {axes}; "
          f"min(hits - leaves) = {expected} in every reader")


if __name__ == "__main__":
    assert len(sys.argv) > 1, __doc__
    for d in sys.argv[1:]:
        check(d)
