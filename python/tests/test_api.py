"""The Python package's API: maps, runs, sweeps, reports, the registry, and Python
controllers in runs, sweeps and the command (docs/python.md)."""

import json
import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import bugnav
import controllers


def command(args, env=None, cwd=None):
    """`python -m bugnav ARGS`: the package's command."""
    return subprocess.run(
        [sys.executable, "-m", "bugnav", *args], capture_output=True, text=True, env=env, cwd=cwd
    )


# Maps


def test_load_map_reads_a_map_and_draws_it(maps):
    m = bugnav.load_map(maps / "one_wall.toml")
    assert m.name == "one wall"
    assert m.walls >= 1
    assert m.start == (-4.0, -4.0)
    svg = m._repr_svg_()
    assert svg.startswith("<svg") and "</svg>" in svg
    assert "one wall" in repr(m)


def test_load_map_takes_the_commands_import_options(maps, tmp_path):
    m = bugnav.load_map(maps / "one_wall.toml", start=(1.0, 2.0, 0.5), target=(3, 4))
    assert m.start == (1.0, 2.0) and m.target == (3.0, 4.0)
    png = tmp_path / "one_wall.png"
    m.save(png, resolution=0.05)
    back = bugnav.load_map(png, resolution=0.05, origin=(-6, -6), start=(1, 2), target=(3, 4))
    assert back.walls > 0


def test_bad_maps_and_options_are_one_line_errors(maps, tmp_path):
    with pytest.raises(bugnav.BugnavError, match="nowhere.toml"):
        bugnav.load_map(tmp_path / "nowhere.toml")
    with pytest.raises(bugnav.BugnavError, match="unknown option 'colour'"):
        bugnav.load_map(maps / "one_wall.toml", colour="red")
    with pytest.raises(bugnav.BugnavError, match="resolution"):
        bugnav.load_map(maps / "one_wall.toml", resolution=-1)
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 3\n")
    with pytest.raises(bugnav.BugnavError) as e:
        bugnav.load_map(bad)
    assert "bad.toml" in str(e.value) and "\n" not in str(e.value)


def test_generate_map_is_the_studys_generator():
    a, b = bugnav.generate_map(3), bugnav.generate_map(3)
    assert a.to_toml() == b.to_toml()
    assert a.to_toml() != bugnav.generate_map(4).to_toml()
    assert "seed 3" in a.name
    thick = bugnav.generate_map(3, wall_thickness=0.4)
    assert thick.to_toml() != a.to_toml()
    with pytest.raises(bugnav.BugnavError, match="p_straight|p-straight"):
        bugnav.generate_map(3, p_straight=2.0)


# Runs of built-in algorithms


def test_the_readme_example_reaches_the_goal(maps):
    ep = bugnav.run(bugnav.load_map(maps / "one_wall.toml"), "bug2")
    assert ep.summary["outcome"] == "reached_goal"


def test_run_gives_the_commands_summary_for_the_same_seed(maps, tmp_path):
    for algo, seed, fp in [("alg2", 7, 0.002), ("com", 3, 0.0), ("tangentbug", 1, 0.0)]:
        ep = bugnav.run(maps / "mirrored_g.toml", algo, seed=seed, noise={"false_positive": fp})
        out = tmp_path / f"{algo}"
        r = command(["run", "--map", str(maps / "mirrored_g.toml"), "--algo", algo,
                     "--seed", str(seed), "--false-positive", str(fp), "--out", str(out)])
        assert r.returncode == 0, r.stderr
        cli = json.loads((out / "summary.json").read_text())
        assert ep.summary == cli
        # And the same trajectory, row for row.
        csv = pd.read_csv(out / "trajectory.csv", keep_default_na=False)
        assert list(csv.columns) == list(ep.trajectory.columns)
        assert (csv["tick"].to_numpy() == ep.trajectory["tick"].to_numpy()).all()
        assert np.allclose(csv["x"], ep.trajectory["x"], rtol=0, atol=1e-12)
        assert list(csv["state"]) == list(ep.trajectory["state"])
        assert list(csv["events"]) == list(ep.trajectory["events"])
        rays = [c for c in csv.columns if c.startswith("ray_")]
        assert len(rays) == (120 if algo == "tangentbug" else 24)
        readings = pd.read_csv(out / "trajectory.csv", usecols=rays)[rays].to_numpy(dtype=float)
        assert np.array_equal(readings, ep.trajectory[rays].to_numpy(), equal_nan=True)
        assert ep.to_svg() == (out / "run.svg").read_text()


def test_run_takes_every_noise_axis_and_says_so(maps):
    assert bugnav.NOISE_KEYS[:2] == ("odometry_sigma", "velocity_sigma")
    assert len(bugnav.NOISE_KEYS) == 8
    for key in bugnav.NOISE_KEYS:
        ep = bugnav.run(maps / "room_box.toml", "alg2", noise={key: 0.01}, time_limit=20)
        assert ep.summary["ticks"] == 200 or ep.summary["outcome"] == "reached_goal"
    quiet = bugnav.run(maps / "mirrored_g.toml", "com1", seed=2)
    drift = bugnav.run(maps / "mirrored_g.toml", "com1", seed=2,
                       noise={"odometry_sigma": 0.1, "range_sigma": 0.02})
    assert "noise" not in quiet.summary
    assert drift.summary["noise"]["odometry_sigma"] == 0.1
    assert not np.array_equal(drift.trajectory["est_x"], quiet.trajectory["est_x"])
    again = bugnav.run(maps / "mirrored_g.toml", "com1", seed=2,
                       noise={"odometry_sigma": 0.1, "range_sigma": 0.02})
    pd.testing.assert_frame_equal(drift.trajectory, again.trajectory)
    # Another seed, other draws of the same noise.
    other = bugnav.run(maps / "mirrored_g.toml", "com1", seed=3,
                       noise={"odometry_sigma": 0.1, "range_sigma": 0.02})
    assert not np.array_equal(other.trajectory["est_x"][:50], drift.trajectory["est_x"][:50])


def test_trajectory_has_the_trajectory_files_columns_and_types(maps):
    t = bugnav.run(maps / "one_wall.toml", "alg1").trajectory
    assert list(t.columns) == ["tick", "time_s", "x", "y", "heading", "est_x", "est_y", "range",
                               "state", "events", "v_cmd", "w_cmd", "blocked",
                               *[f"ray_{j}" for j in range(24)]]
    assert t["ray_0"].isna().iloc[-1] and t["ray_0"].dtype == np.float64
    assert t["tick"].dtype == np.int64 and t["blocked"].dtype == np.int64
    assert t["x"].dtype == np.float64
    assert t["state"].iloc[-1] == "reached_goal"
    assert (t["events"] == "hit").any()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"algorithm": "bug9"}, "unknown algorithm 'bug9'"),
        ({"noise": {"odometry": 0.1}}, "unknown field `odometry`"),
        ({"noise": {"false_positive": 2.0}}, "a probability"),
        ({"noise": {"odometry_sigma": 0.1, "velocity_sigma": 0.1}}, "exclude each other"),
        ({"time_limit": -1}, "time_limit"),
        ({"sensor": "lidar"}, "unknown sensor 'lidar'"),
        ({"algorithm": "tangentbug", "sensor": "wedge"}, "needs the omnidirectional ring"),
        ({"fn_model": "sometimes"}, "fn_model"),
        ({"algorithm": "py:no_such_module:Bug"}, "No module named 'no_such_module'"),
    ],
)
def test_bad_run_parameters_are_one_line_errors(maps, kwargs, message):
    args = {"algorithm": "com", **kwargs}
    with pytest.raises(bugnav.BugnavError, match=message) as e:
        bugnav.run(maps / "one_wall.toml", **args)
    assert "\n" not in str(e.value)


def test_algorithms_lists_the_registry():
    names = [a["name"] for a in bugnav.algorithms()]
    assert names[:6] == ["wf", "com", "com1", "bug2", "alg1", "alg2"]
    tb = next(a for a in bugnav.algorithms() if a["name"] == "tangentbug")
    assert tb["sensor"] == "omni:120" and tb["state_bytes"] > 0 and tb["summary"]


# Python controllers


def test_a_python_controller_runs_in_the_simulator(maps):
    ep = bugnav.run(maps / "one_wall.toml", controllers.Toward, time_limit=60)
    assert ep.summary["algorithm"] == "py:controllers:Toward"
    assert ep.summary["ticks"] == 600
    assert set(ep.trajectory["state"][:-1]) == {"toward"}
    assert ep.summary["contacts"] > 0  # it drives into the wall: nothing but the command


def test_a_python_controller_sees_the_robots_sensors(maps):
    controllers.Watcher.seen.clear()
    bugnav.run(maps / "room_box.toml", controllers.Watcher, time_limit=0.3)
    tick, ranges, angles, target_range, x, y = controllers.Watcher.seen[0]
    assert tick == 0 and len(ranges) == 24 and len(angles) == 24
    assert angles[1] == pytest.approx(math.pi / 2)
    assert np.isinf(ranges).any() or (ranges <= 2.0).all()
    assert target_range > 0
    controllers.Watcher.seen.clear()
    bugnav.run(maps / "room_box.toml", controllers.Watcher, time_limit=0.3, sensor="omni:36")
    _, ranges, angles, _, _, _ = controllers.Watcher.seen[0]
    assert len(ranges) == 36 and angles[9] == pytest.approx(math.pi / 2)
    with pytest.raises(bugnav.BugnavError, match="needs the omnidirectional ring"):
        bugnav.run(maps / "room_box.toml", controllers.OmniOnly, sensor="wedge")


def test_a_python_controllers_rng_follows_the_seed(maps):
    a = bugnav.run(maps / "room_box.toml", controllers.Noisy, seed=4, time_limit=30).trajectory
    b = bugnav.run(maps / "room_box.toml", controllers.Noisy, seed=4, time_limit=30).trajectory
    c = bugnav.run(maps / "room_box.toml", controllers.Noisy, seed=5, time_limit=30).trajectory
    pd.testing.assert_frame_equal(a, b)
    assert not a["w_cmd"].equals(c["w_cmd"])


def test_a_python_controller_can_give_up(maps):
    ep = bugnav.run(maps / "room_box.toml", controllers.GivesUp)
    assert ep.summary["outcome"] == "unreachable" and ep.summary["ticks"] == 4


def test_a_python_controllers_exception_reaches_the_caller(maps):
    with pytest.raises(ZeroDivisionError, match="raised at tick 5"):
        bugnav.run(maps / "room_box.toml", controllers.Raises)
    with pytest.raises(TypeError, match=r"must return \(v, omega\)"):
        bugnav.run(maps / "room_box.toml", controllers.BadReturn)
    # And nothing is left over for the next run.
    assert bugnav.run(maps / "one_wall.toml", "bug2").summary["outcome"] == "reached_goal"


# Sweeps


def small_study(algorithms, maps=3):
    return {
        "name": "py-test",
        "seed": 11,
        "time_limit": 120.0,
        "experiment": [{
            "name": "drift",
            "algorithms": algorithms,
            "environments": {"generated": maps},
            "noise": {"odometry_sigma": [0.0, 0.1]},
        }],
    }


def test_sweep_of_a_study_dict_with_a_python_controller_is_deterministic(tmp_path):
    study = small_study(["com", controllers.Noisy, controllers.Toward])
    one = bugnav.sweep(study, out=tmp_path / "one", jobs=1)
    two = bugnav.sweep(study, out=tmp_path / "two", jobs=2)
    assert len(one) == 3 * 3 * 2
    assert set(one["algorithm"]) == {"com", "py:controllers:Noisy", "py:controllers:Toward"}
    pd.testing.assert_frame_equal(one, two)
    assert (tmp_path / "one" / "runs.csv").read_bytes() == (tmp_path / "two" / "runs.csv").read_bytes()


def test_sweep_returns_runs_parquets_columns_and_types(repo, tmp_path):
    df = bugnav.sweep(repo / "examples" / "studies" / "smoke.toml", out=tmp_path / "smoke")
    parquet = pd.read_parquet(tmp_path / "smoke" / "runs.parquet")
    pd.testing.assert_frame_equal(df, parquet)
    assert df.attrs["out"] == str(tmp_path / "smoke")
    assert df["success"].dtype == bool and df["episode"].dtype == np.int64


def test_sweep_with_no_folder_writes_a_temporary_one():
    df = bugnav.sweep(small_study(["com"], maps=1))
    assert len(df) == 2 and "bugnav-sweep-" in df.attrs["out"]


def test_a_python_controllers_exception_stops_the_sweep(tmp_path):
    with pytest.raises(ZeroDivisionError):
        bugnav.sweep(small_study(["com", controllers.Raises]), out=tmp_path / "r", jobs=2)
    provenance = json.loads((tmp_path / "r" / "provenance.json").read_text())
    assert provenance["complete"] is False


def test_bad_studies_are_one_line_errors(tmp_path):
    with pytest.raises(bugnav.BugnavError, match="algorithms: unknown algorithm 'bug9'"):
        bugnav.sweep(small_study(["bug9"]), out=tmp_path / "x")
    with pytest.raises(bugnav.BugnavError, match="missing field `experiment`"):
        bugnav.sweep({"name": "empty"}, out=tmp_path / "y")


# Reports and the command


def test_report_of_a_sweep_with_a_python_controller(tmp_path):
    out = tmp_path / "rep"
    bugnav.sweep(small_study(["com", controllers.Toward]), out=out)
    index = bugnav.report(out, resamples=200, trajectories=True)
    assert index == out / "report" / "index.html"
    assert "py:controllers:Toward" in index.read_text()


def test_a_study_file_naming_a_python_controller_runs_through_the_command(
    tmp_path, env_with_controllers
):
    study = tmp_path / "study.toml"
    study.write_text(
        'name = "cli-py"\nseed = 3\ntime_limit = 60.0\n'
        '[[experiment]]\nname = "e"\n'
        'algorithms = ["alg2", "py:controllers:Noisy"]\n'
        "environments = { generated = 2 }\n"
    )
    out = tmp_path / "res"
    r = command(["sweep", str(study), "--out", str(out), "--jobs", "2"], env=env_with_controllers)
    assert r.returncode == 0, r.stderr
    runs = pd.read_csv(out / "runs.csv")
    assert set(runs["algorithm"]) == {"alg2", "py:controllers:Noisy"}
    # The same results as the API gives for the same study.
    df = bugnav.sweep(study, out=tmp_path / "api")
    assert (out / "runs.csv").read_bytes() == (tmp_path / "api" / "runs.csv").read_bytes()
    # It reports, and an episode of the Python controller re-runs exactly.
    r = command(["report", str(out), "--no-trajectories", "--resamples", "100"],
                env=env_with_controllers)
    assert r.returncode == 0, r.stderr
    episode = int(df[df["algorithm"] == "py:controllers:Noisy"]["episode"].iloc[0])
    r = command(["run", "--from", str(out), "--episode", str(episode), "--out",
                 str(tmp_path / "again")], env=env_with_controllers)
    assert r.returncode == 0, r.stderr
    assert "reproduced exactly" in r.stdout


def test_the_command_says_where_python_controllers_run(tmp_path):
    study = tmp_path / "study.toml"
    study.write_text(
        'name = "x"\n[[experiment]]\nname = "e"\nalgorithms = ["py:no_such_module:Bug"]\n'
        "environments = { generated = 1 }\n"
    )
    r = command(["sweep", str(study), "--out", str(tmp_path / "o")])
    assert r.returncode == 1
    assert r.stderr.count("\n") == 1 and "No module named 'no_such_module'" in r.stderr


def test_a_python_controllers_exception_stops_the_commands_sweep(tmp_path, env_with_controllers):
    study = tmp_path / "study.toml"
    study.write_text(
        'name = "raises"\nseed = 3\ntime_limit = 60.0\n'
        '[[experiment]]\nname = "e"\n'
        'algorithms = ["com", "py:controllers:Raises"]\n'
        "environments = { generated = 20 }\n"
    )
    out = tmp_path / "res"
    r = command(["sweep", str(study), "--out", str(out), "--jobs", "2"], env=env_with_controllers)
    assert r.returncode == 1
    errors = [l for l in r.stderr.splitlines() if l.strip()]
    assert len(errors) == 1 and "ZeroDivisionError" in errors[0], r.stderr
    provenance = json.loads((out / "provenance.json").read_text())
    assert provenance["complete"] is False


def test_events_must_be_a_collection(maps):
    class Str:
        def step(self, obs):
            self.events = "hit"
            return 0.0, 0.0

    with pytest.raises(TypeError, match="not a str"):
        bugnav.run(maps / "room_box.toml", Str)


def test_a_redefined_class_is_described_anew(maps, tmp_path):
    class Redo:
        """First."""

        def step(self, obs):
            return 0.0, 0.0

    bugnav.run(maps / "room_box.toml", Redo, time_limit=1)

    class Redo:  # noqa: F811 - the notebook case: the same name, a new class
        """Second."""

        robot = "omni"

        def step(self, obs):
            return 0.0, 0.0

    ep = bugnav.run(maps / "room_box.toml", Redo, time_limit=1)
    assert ep.summary["sensor"] == "omni:120"
    with pytest.raises(bugnav.BugnavError, match="frame"):
        bugnav.sweep(small_study(["com"], maps=1), out=tmp_path / "never", frame="arrow")
    assert not (tmp_path / "never").exists(), "checked before the sweep"
