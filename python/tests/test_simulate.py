# cablekit.simulate against `cablekit simulate --json` of the same robot, exercise and controller,
# and its errors. Both run the library's simulateExercise, so these are tests of the binding (every
# keyword reaches the same option as the command's flag, the arrays are the record), not of the
# physics: the simulator and the controllers are checked against independent numbers in the C++
# tests (tests/test_simulator*.cpp, test_control_*.cpp, test_simulation.cpp).
import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import cablekit

HERE = os.path.dirname(os.path.abspath(__file__))


def cli_path():
    cli = os.environ.get("CABLEKIT_CLI")
    if cli:
        return cli
    guess = os.path.join(HERE, "..", "..", "build", "apps", "cablekit")
    if not os.path.exists(guess):
        pytest.skip("no cablekit binary (CABLEKIT_CLI unset and build/apps/cablekit missing)")
    return guess


def cli_simulate(*args):
    out = subprocess.run([cli_path(), "simulate", *args, "--json"], capture_output=True, text=True)
    assert out.returncode in (0, 1), out.stderr  # 1: the run failed its verdict, still JSON
    return json.loads(out.stdout)


def assert_same_tracking(py, cli):
    for part in ("position", "orientation"):
        a, b = py["tracking"][part], cli["tracking"][part]
        assert a["count"] == b["count"]
        for key in ("mean_absolute", "rms", "standard_deviation", "max_absolute"):
            assert a[key] == pytest.approx(b[key], rel=1e-9, abs=1e-15), (part, key)


def assert_same_verdict(py, cli):
    assert py["ok"] == cli["ok"]
    assert py["status"] == cli["status"]
    v = cli["verdict"]
    for mine, theirs in ((py["findings"], v["findings"]), (py["notes"], v["notes"])):
        assert [f["kind"] for f in mine] == [f["kind"] for f in theirs]
        for f, g in zip(mine, theirs):
            assert f["cycles"] == g["cycles"]
            assert f["first_time"] == pytest.approx(g["first_time"], abs=1e-6)
            assert f["worst"] == pytest.approx(g["worst"], rel=1e-9)
            assert f.get("cable") == g.get("cable")


@pytest.fixture(scope="module")
def ennaiem():
    return cablekit.Robot("ennaiem")


@pytest.fixture(scope="module")
def joint_run(ennaiem):
    return cablekit.simulate(ennaiem, "ennaiem_figure8", controller="joint", duration=3.0)


def test_joint_controller_matches_the_command(joint_run):
    cli = cli_simulate("ennaiem", "--exercise", "ennaiem_figure8", "--duration", "3")
    assert cli["controller"] == "joint"
    assert_same_tracking(joint_run, cli)
    assert_same_verdict(joint_run, cli)
    assert joint_run["physics_steps"] == cli["physics_steps"]
    assert len(joint_run["t"]) == cli["control_cycles"]
    assert joint_run["cable_damping_time"] == pytest.approx(cli["cable_damping_time"], rel=1e-12)
    assert joint_run["viscous_friction"] == pytest.approx(cli["viscous_friction"], rel=1e-12)
    # The record's tension extremum is the command's max_tension.
    assert joint_run["tension"].max() == pytest.approx(cli["max_tension"], rel=1e-9)


def test_other_settings_match_the_command(ennaiem):
    # A lower bandwidth, a static feed-forward and a slower control rate change every figure.
    r = cablekit.simulate(ennaiem, "ennaiem_figure8", duration=1.5, bandwidth=10.0,
                          feed_forward="static", control_rate=500.0)
    cli = cli_simulate("ennaiem", "--exercise", "ennaiem_figure8", "--duration", "1.5",
                       "--bandwidth", "10", "--feed-forward", "static", "--control-rate", "500")
    assert_same_tracking(r, cli)
    assert_same_verdict(r, cli)


def test_force_controller_matches_the_command():
    r = cablekit.simulate(cablekit.Robot("sophia3"), "polygon_sophia3", controller="force",
                          duration=2.0)
    cli = cli_simulate("sophia3", "--exercise", "polygon_sophia3", "--controller", "force",
                       "--duration", "2")
    assert_same_tracking(r, cli)
    assert_same_verdict(r, cli)


def test_a_spatial_robot_matches_the_command():
    # 3R3T: the orientation error is the rotation vector of R_t R_m^T.
    cube2 = cablekit.Robot("cube2")
    r = cablekit.simulate(cube2, "cube2_frontal_circle", duration=2.0)
    cli = cli_simulate("cube2", "--exercise", "cube2_frontal_circle", "--duration", "2")
    assert cube2.motion == "3R3T" and r["tension"].shape[1] == cube2.num_cables
    assert r["tracking"]["orientation"]["count"] > 0
    assert_same_tracking(r, cli)
    assert_same_verdict(r, cli)


def test_plant_options_match_the_command(ennaiem):
    r = cablekit.simulate(ennaiem, "ennaiem_figure8", duration=1.0, cable_damping=0.01,
                          friction=0.0)
    cli = cli_simulate("ennaiem", "--exercise", "ennaiem_figure8", "--duration", "1",
                       "--cable-damping", "0.01", "--friction", "0")
    assert r["cable_damping_time"] == cli["cable_damping_time"] == 0.01
    assert r["viscous_friction"] == cli["viscous_friction"] == 0.0
    assert_same_tracking(r, cli)


def test_the_gil_is_released_while_it_runs(ennaiem):
    # The main thread keeps running Python while the whole exercise (15 s) is simulated.
    done = {}
    th = threading.Thread(target=lambda: done.setdefault(
        "run", cablekit.simulate(ennaiem, "ennaiem_figure8")))
    stamps = [time.perf_counter()]
    th.start()
    while th.is_alive():
        stamps.append(time.perf_counter())
    th.join()
    elapsed = stamps[-1] - stamps[0]
    assert done["run"]["ok"] and len(done["run"]["t"]) == 15000
    assert elapsed > 0.02
    assert max(np.diff(stamps)) < 0.5 * elapsed


def test_record_shapes_and_contents(ennaiem, joint_run):
    r = joint_run
    n = len(r["t"])
    assert n == 3000  # 3 s at 1 kHz
    assert r["reference"].shape == (n, ennaiem.dof) and r["simulated"].shape == (n, ennaiem.dof)
    assert r["tension"].shape == (n, ennaiem.num_cables)
    np.testing.assert_allclose(np.diff(r["t"]), 1e-3, rtol=1e-9)
    # Row k ends at (k + 1) periods; its reference is the exercise at that time.
    assert r["t"][0] == pytest.approx(1e-3, rel=1e-12)
    tr = cablekit.Trajectory("ennaiem_figure8")
    p, _, _ = tr.sample(tr.times[0] + r["t"])
    np.testing.assert_allclose(r["reference"], p, atol=1e-9)
    # The tracking errors are those of the record's arrays.
    nt = 2  # 1R2T: x, y, then the angle
    e = np.linalg.norm(r["reference"][:, :nt] - r["simulated"][:, :nt], axis=1)
    pos = r["tracking"]["position"]
    assert pos["max_absolute"] == pytest.approx(e.max(), rel=1e-12)
    assert pos["rms"] == pytest.approx(np.sqrt(np.mean(e**2)), rel=1e-9)
    assert r["ok"] and r["findings"] == [] and r["status"] == "ok"
    assert pos["max_absolute"] < 0.05
    assert np.all(r["tension"] > 0)


def test_a_trajectory_object_runs_like_its_name(ennaiem, joint_run):
    r = cablekit.simulate(ennaiem, cablekit.Trajectory("ennaiem_figure8"), duration=3.0)
    assert r["exercise"] == "ennaiem_figure8"
    np.testing.assert_array_equal(r["simulated"], joint_run["simulated"])


def test_a_failing_run_reports_findings(ennaiem):
    # A tight divergence bound: the run is judged failed, from its first cycle above the bound.
    r = cablekit.simulate(ennaiem, "ennaiem_figure8", duration=1.0, max_error=1e-7)
    assert not r["ok"]
    kinds = [f["kind"] for f in r["findings"]]
    assert "position_diverged" in kinds
    f = r["findings"][kinds.index("position_diverged")]
    e = np.linalg.norm(r["reference"][:, :2] - r["simulated"][:, :2], axis=1)
    assert f["cycles"] == int(np.sum(e > 1e-7))
    assert f["worst"] == pytest.approx(e.max(), rel=1e-12)
    assert f["first_time"] == pytest.approx(r["t"][np.argmax(e > 1e-7)], abs=1e-12)


def test_a_failing_verdict_matches_the_command(ennaiem):
    # 0.01 mm: the joint run's error exceeds it for part of the run; both judge it diverged.
    r = cablekit.simulate(ennaiem, "ennaiem_figure8", duration=2.0, max_error=1e-5)
    cli = cli_simulate("ennaiem", "--exercise", "ennaiem_figure8", "--duration", "2",
                       "--max-error", "0.01")
    assert not r["ok"] and [f["kind"] for f in r["findings"]] == ["position_diverged"]
    assert 0 < r["findings"][0]["cycles"] < len(r["t"])
    assert_same_verdict(r, cli)


def test_errors_carry_the_libraries_messages(ennaiem):
    # The library's messages, with the settings named as keywords (the command names options).
    def raises(match, *args, **kw):
        with pytest.raises(cablekit.Error, match=match):
            cablekit.simulate(*args, **kw)

    raises("^controller fast: unknown", ennaiem, "ennaiem_figure8", controller="fast")
    raises("^control_rate 20000: must be > 0 and at most physics_rate", ennaiem,
           "ennaiem_figure8", control_rate=20000.0)
    raises("^physics_rate -1: must be > 0", ennaiem, "ennaiem_figure8", physics_rate=-1.0)
    raises("whole number of physics steps", ennaiem, "ennaiem_figure8", control_rate=3000.0)
    raises("^exercise ennaiem_figure8: a planar_rigid trajectory, but robot cube moves as",
           cablekit.Robot("cube"), "ennaiem_figure8")
    raises("^bandwidth 0: must be > 0", ennaiem, "ennaiem_figure8", bandwidth=0.0)
    raises("ennaiem_figure9", ennaiem, "ennaiem_figure9")
    raises("^friction -1: must be finite and >= 0", ennaiem, "ennaiem_figure8", friction=-1.0)
    raises("^max_error 0: must be > 0", ennaiem, "ennaiem_figure8", max_error=0.0)
    raises("^radius 0: must be > 0", cablekit.Robot("sophia3"), controller="tunnel", radius=0.0)
    raises("^drive voltage: only for controller joint", ennaiem, "ennaiem_figure8",
           controller="force", drive="voltage")
    raises("^hand_start 3, hand_end 1: need 0 <= start < end", ennaiem, "ennaiem_figure8",
           hand="push", hand_start=3.0, hand_end=1.0)
    raises("^track_blocks: robot ennaiem has no moving blocks", ennaiem, "ennaiem_figure8",
           track_blocks=True)
    raises("^exercise: required for controller joint", ennaiem)
    raises("^blocks: takes at most 12 block coordinates, got 20", cablekit.Robot("sophia3"),
           "polygon_sophia3", blocks=[0.0] * 20)
    raises("^start: needs \\(x, y\\) in m", cablekit.Robot("sophia3"), controller="tunnel",
           start=(0.1, 0.2, 0.3))
    with pytest.raises(TypeError, match="unknown keyword argument 'bandwith'"):
        cablekit.simulate(ennaiem, "ennaiem_figure8", bandwith=10.0)
    with pytest.raises(TypeError, match="bandwidth: wrong type"):
        cablekit.simulate(ennaiem, "ennaiem_figure8", bandwidth="fast")
    with pytest.raises(TypeError):
        cablekit.simulate(ennaiem, 42)


# Runs not fed to the command above: each controller and each kind of setting, compared with the
# command's whole JSON document (both run simulateExercise; only the wall time may differ).
VOLATILE = {"wall_time", "real_time_factor", "files"}
PYTHON_ONLY = {"t", "reference", "simulated", "tension", "extra", "extra_columns", "summary",
               "findings", "notes"}


def assert_same_document(py, cli):
    mine = {k: v for k, v in py.items() if k not in VOLATILE | PYTHON_ONLY}
    theirs = {k: v for k, v in cli.items() if k not in VOLATILE}
    assert mine == theirs


@pytest.mark.parametrize("settings,args", [
    (dict(controller="tunnel", duration=3.0),
     ["sophia3", "--controller", "tunnel", "--duration", "3"]),
    (dict(controller="tunnel", duration=2.0, radius=0.03, wall_stiffness=2000.0,
          target=(0.05, 0.02)),
     ["sophia3", "--controller", "tunnel", "--duration", "2", "--radius", "30",
      "--wall-stiffness", "2", "--target", "50,20"]),
    (dict(controller="wall", duration=2.0, wall_angle=np.radians(110.0)),
     ["sophia3", "--controller", "wall", "--duration", "2", "--wall-angle", "110"]),
    (dict(exercise="polygon_sophia3", controller="force", duration=1.5, hand="push",
          hand_start=0.5, hand_end=1.0, hand_force=8.0, tilt=np.radians(20.0)),
     ["sophia3", "--exercise", "polygon_sophia3", "--controller", "force", "--duration", "1.5",
      "--hand", "push", "--hand-start", "0.5", "--hand-end", "1", "--hand-force", "8",
      "--tilt", "20"]),
    (dict(exercise="cube2_frontal_circle", duration=1.0, drive="voltage", pwm_bits=10),
     ["cube2", "--exercise", "cube2_frontal_circle", "--duration", "1", "--drive", "voltage",
      "--pwm-bits", "10"]),
])
def test_every_controller_and_setting_matches_the_command(settings, args):
    settings = dict(settings)
    exercise = settings.pop("exercise", None)
    r = cablekit.simulate(cablekit.Robot(args[0]), exercise, **settings)
    assert_same_document(r, cli_simulate(*args))
    assert r["extra"].shape == (len(r["t"]), len(r["extra_columns"]))
    assert r["summary"]


def test_repeated_cycles_give_the_iso_9283_measures(ennaiem):
    # Two cycles of the closed figure-8: its rest points measured twice each.
    r = cablekit.simulate(ennaiem, "ennaiem_figure8", repeat=2, duration=0.0)
    cli = cli_simulate("ennaiem", "--exercise", "ennaiem_figure8", "--repeat", "2")
    assert_same_document(r, cli)
    assert r["pose_measures"] and all(p["count"] == 2 for p in r["pose_measures"])
    assert len(r["t"]) == round(2 * cablekit.Trajectory("ennaiem_figure8").duration * 1e3)


def test_moving_blocks_track_the_end_effector():
    sophia3 = cablekit.Robot("sophia3")
    r = cablekit.simulate(sophia3, "polygon_sophia3", track_blocks=True, duration=1.0)
    cli = cli_simulate("sophia3", "--exercise", "polygon_sophia3", "--blocks", "track",
                       "--duration", "1")
    assert_same_document(r, cli)
    assert r["blocks"] == "track"


def test_the_stub_lists_every_keyword_with_its_default():
    # cablekit.pyi's simulate() signature against the module's own table of keywords.
    import ast
    tree = ast.parse(open(os.path.join(HERE, "..", "cablekit.pyi")).read())
    fn = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "simulate")
    stub = {a.arg: ast.literal_eval(d) for a, d in zip(fn.args.kwonlyargs, fn.args.kw_defaults)}
    defaults = cablekit.simulation_defaults()
    assert list(stub) == list(defaults)
    for k, v in defaults.items():
        if isinstance(v, float):
            assert stub[k] == pytest.approx(v, rel=1e-15), k
        else:
            assert stub[k] == v, k
