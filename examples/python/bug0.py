"""Bug0 in Python, swept against bugnav's Com and Alg2 under odometry drift.

    pip install .            # from the clone: bugnav, with its native module
    pip install pandas pyarrow matplotlib
    python examples/python/bug0.py [--maps 100] [--out out/bug0]

Writes the results folder (runs.csv, runs.parquet) and success_vs_drift.png into --out.
The notebook bug0.ipynb is the same, step by step.
"""

import argparse

import numpy as np

import bugnav


class Bug0:
    """Bug0: head for the target; at a wall, follow it (wall on the right) until the way to the target is free."""

    WALL = 0.4  # distance kept from the wall, m

    def __init__(self):
        self.state, self.events = "to_target", ()

    def step(self, obs):
        a, r = obs.ray_angles, obs.ranges
        if obs.tick == 0:  # the rays ahead and on the right, found once
            self.ahead, self.side = np.abs(a) < 0.55, np.isclose(a, -np.pi / 2)
        front, right = r[self.ahead].min(), r[self.side].min()
        self.events = ()
        if self.state == "to_target":
            if front > self.WALL:
                return 0.3, 2.0 * obs.target_bearing
            self.state, self.events = "follow_wall", ("hit",)
        toward = r[np.abs(a - obs.target_bearing) < 0.03]
        if abs(obs.target_bearing) < 0.5 and toward.size and toward.min() > 1.0:
            self.state, self.events = "to_target", ("leave",)
            return 0.3, 0.0
        if front < self.WALL:
            return 0.0, 0.8  # turn left, away from the wall ahead
        if right > 2 * self.WALL:
            return 0.15, -0.8  # lost the wall: turn right, round its end
        return 0.25, -2.0 * (right - self.WALL)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--maps", type=int, default=100, help="generated environments")
    p.add_argument("--out", default="out/bug0", help="results folder")
    args = p.parse_args()
    study = {
        "name": "bug0-vs-drift",
        "seed": 2018,
        "time_limit": 300.0,
        "experiment": [{
            "name": "odometry",
            "algorithms": [Bug0, "com", "alg2"],
            "environments": {"generated": args.maps},
            "noise": {"odometry_sigma": [0.0, 0.05, 0.1, 0.2]},
        }],
    }
    runs = bugnav.sweep(study, out=args.out, force=True)
    runs["algorithm"] = runs["algorithm"].replace(bugnav.controller_name(Bug0), "bug0 (Python)")
    success = runs.groupby(["algorithm", "odometry_sigma"])["success"].mean().unstack(0)
    print((100 * success).round(1).to_string())

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ax = (100 * success).plot(marker="o", figsize=(6, 4))
    ax.set(xlabel="odometry sigma (m per 0.1 s tick)", ylabel="success rate (%)",
           title=f"Bug0 (Python) against Com and Alg2, {args.maps} maps")
    plt.tight_layout()
    plt.savefig(f"{args.out}/success_vs_drift.png", dpi=120)
    print(f"wrote {args.out}/success_vs_drift.png")


if __name__ == "__main__":
    main()
