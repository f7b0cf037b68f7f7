"""The Python package's speed: simulated ticks per second on one core for a trivial
Python controller, and for built-in controllers run through bugnav.sweep against the
same study run by the `bugnav` command.

    pip install . pandas pyarrow
    python bench/python_ticks.py

Ticks per second are marginal: two sweeps whose episodes differ only in length (a
controller that turns on the spot never ends early), the difference in ticks over the
difference in time, so the per-episode set-up (map generation, A*, files) drops out.
Best of three repetitions each, one worker thread.
"""

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import bugnav

REPO = Path(__file__).resolve().parents[1]


class Spin:
    """Turns on the spot: the least a controller can do."""

    def step(self, obs):
        return 0.0, 0.5


def study(algorithm, time_limit, maps=10):
    return {
        "name": "python-bench",
        "seed": 1,
        "time_limit": time_limit,
        "experiment": [{"name": "e", "algorithms": [algorithm],
                        "environments": {"generated": maps}}],
    }


def best_sweep(s, jobs=1):
    best, ticks = float("inf"), 0
    for _ in range(3):
        with tempfile.TemporaryDirectory() as out:
            t = time.perf_counter()
            df = bugnav.sweep(s, out=out, jobs=jobs)
            best = min(best, time.perf_counter() - t)
            ticks = int(df["ticks"].sum())
    return best, ticks


def marginal(algorithm):
    short, n_short = best_sweep(study(algorithm, 100.0))
    long, n_long = best_sweep(study(algorithm, 1000.0))
    return (n_long - n_short) / (long - short)


def main():
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    print(f"trivial Python controller (turn on the spot), one worker: "
          f"{marginal(Spin):,.0f} simulated ticks/s (marginal)")
    print(f"built-in wf through bugnav.sweep, same: {marginal('wf'):,.0f} simulated ticks/s")
    smoke = REPO / "examples" / "studies" / "smoke.toml"
    api, _ = best_sweep(str(smoke), jobs=2)
    commands = {"python -m bugnav": [sys.executable, "-m", "bugnav"]}
    binary = REPO / "target" / "release" / "bugnav"
    if binary.exists():  # built by `cargo build --release`
        commands["target/release/bugnav"] = [str(binary)]
    times = []
    for name, cmd in commands.items():
        best = float("inf")
        for _ in range(3):
            with tempfile.TemporaryDirectory() as out:
                t = time.perf_counter()
                subprocess.run([*cmd, "sweep", str(smoke), "--out", out, "--jobs", "2"],
                               check=True, capture_output=True)
                best = min(best, time.perf_counter() - t)
        times.append(f"{name} {best:.2f} s")
    print(f"examples/studies/smoke.toml (300 episodes of the built-in bugs), 2 threads: "
          f"bugnav.sweep {api:.2f} s; {'; '.join(times)} (whole processes)")


if __name__ == "__main__":
    main()
