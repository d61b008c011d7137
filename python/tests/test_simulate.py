# cablekit.simulate against `cablekit simulate --json`, the command's independent run of the same
# robot, exercise and controller (apps/cmd_simulate.cpp), and its errors.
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
    r = cablekit.simulate(ennaiem, "ennaiem_figure8", duration=1.0, max_position_error=1e-7)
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
    r = cablekit.simulate(ennaiem, "ennaiem_figure8", duration=2.0, max_position_error=1e-5)
    cli = cli_simulate("ennaiem", "--exercise", "ennaiem_figure8", "--duration", "2",
                       "--max-error", "0.01")
    assert not r["ok"] and [f["kind"] for f in r["findings"]] == ["position_diverged"]
    assert 0 < r["findings"][0]["cycles"] < len(r["t"])
    assert_same_verdict(r, cli)


def test_errors_carry_the_libraries_messages(ennaiem):
    with pytest.raises(cablekit.Error, match="controller 'fast'"):
        cablekit.simulate(ennaiem, "ennaiem_figure8", controller="fast")
    with pytest.raises(cablekit.Error, match="control_rate 20000"):
        cablekit.simulate(ennaiem, "ennaiem_figure8", control_rate=20000.0)
    with pytest.raises(cablekit.Error, match="physics_rate -1"):
        cablekit.simulate(ennaiem, "ennaiem_figure8", physics_rate=-1.0)
    with pytest.raises(cablekit.Error, match="whole number of physics steps|physics step"):
        cablekit.simulate(ennaiem, "ennaiem_figure8", control_rate=3000.0)
    with pytest.raises(cablekit.Error, match="moves as"):
        cablekit.simulate(cablekit.Robot("cube"), "ennaiem_figure8")
    with pytest.raises(cablekit.Error, match="bandwidth"):
        cablekit.simulate(ennaiem, "ennaiem_figure8", bandwidth=0.0)
    with pytest.raises(cablekit.Error):
        cablekit.simulate(ennaiem, "ennaiem_figure9")
    with pytest.raises(cablekit.Error, match="viscous_friction"):
        cablekit.simulate(ennaiem, "ennaiem_figure8", friction=float("nan"))
    with pytest.raises(cablekit.Error, match="max_position_error"):
        cablekit.simulate(ennaiem, "ennaiem_figure8", max_position_error=0.0)
    with pytest.raises(TypeError):
        cablekit.simulate(ennaiem, 42)
