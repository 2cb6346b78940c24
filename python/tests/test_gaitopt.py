"""gaitopt from Python against the `gait` command line: the same results to the last bit, the
same field paths in errors, and the same sweep whatever the thread count."""

import _thread
import json
import pathlib
import signal
import threading

import numpy as np
import pytest

import gaitopt
from conftest import REPO, canonical

SMALL = "python/tests/data/small-sweep.json"


def test_shoot_equals_the_cli_json(gait):
    cli = json.loads(gait("shoot", "experiments/thesis-example.json", "--json"))
    py = gaitopt.shoot("experiments/thesis-example.json")
    assert isinstance(py["trajectory"]["angles_deg"], np.ndarray)
    assert py["trajectory"]["angles_deg"].shape == (101, 3)
    assert canonical(gaitopt.to_jsonable(py)) == canonical(cli)


def test_optimize_equals_the_cli_json_and_its_trajectory_ends_the_swing(gait):
    best = "improved.thesis+kuo.fixed-fraction"
    cli = json.loads(
        gait("optimize", "experiments/optimal-gait.json", "--variant", best, "--speed", "1.3", "--json")
    )
    py = gaitopt.optimize("experiments/optimal-gait.json", speed=1.3, variant=best)
    assert py["status"] == "optimal" and py["provenance"]["variant"] == best
    assert canonical(gaitopt.to_jsonable(py)) == canonical(cli)
    t = py["trajectory"]
    assert t["time_s"][0] == 0.0 and abs(t["time_s"][-1] - py["swing_time_s"]) < 1e-12
    # The swing ends on the heel-strike angles the optimum reports.
    assert np.allclose(t["angles_deg"][-1], py["heel_strike_deg"], atol=1e-6)


def test_a_sweep_equals_the_cli_summary(gait, tmp_path):
    gait("sweep", SMALL, "--out", str(tmp_path / "cli"))
    cli = json.loads((tmp_path / "cli" / "summary.json").read_text())
    py = gaitopt.sweep(SMALL, out=tmp_path / "py")
    assert canonical(py) == canonical(cli)
    assert (tmp_path / "py" / "REPORT.md").exists()
    frame = gaitopt.points_frame(py)
    assert len(frame) == 6 and set(frame["variant"]) == {"fixed-fraction", "hip-travel"}


def test_the_cli_and_the_wheel_built_from_the_same_sources_share_their_point_files(gait, tmp_path):
    # The point files' key names the compiled sources, not the running executable (inside
    # Python that is the interpreter, so a rebuilt wheel would have resumed stale points): a
    # Python sweep into the CLI's folder finds every point under its own key and rewrites none.
    gait("sweep", SMALL, "--out", str(tmp_path))
    def keys():
        return {f.name: json.loads(f.read_text())["key"] for f in sorted((tmp_path / "points").rglob("*.json"))}
    before = keys()
    assert len(before) >= 6
    gaitopt.sweep(SMALL, out=tmp_path)
    assert keys() == before


def test_fit_equals_the_cli_json(gait, tmp_path):
    cli = json.loads(gait("fit", "experiments/fit-winter.json", "--out", str(tmp_path / "cli")))
    py = gaitopt.fit("experiments/fit-winter.json", out=tmp_path / "py")
    assert canonical(py) == canonical(cli)
    assert (tmp_path / "py" / "fit.json").read_text() == (tmp_path / "cli" / "fit.json").read_text()
    assert py["residual_rms_deg"] < py["free_pendulum_rms_deg"]


def test_a_dict_and_a_path_give_the_same_result():
    by_path = gaitopt.optimize(SMALL, speed=1.1, variant="hip-travel")
    by_dict = gaitopt.optimize(json.loads((REPO / SMALL).read_text()), speed=1.1, variant="hip-travel")
    assert by_dict["provenance"]["run_file"] == "<dict>"
    for r in (by_path, by_dict):
        del r["provenance"]["run_file"]
    assert canonical(gaitopt.to_jsonable(by_path)) == canonical(gaitopt.to_jsonable(by_dict))


def test_a_run_file_with_variants_needs_one_by_name_and_overrides_edit_it(gait):
    with pytest.raises(ValueError, match=r"--variant.*fixed-fraction, hip-travel"):
        gaitopt.optimize(SMALL, speed=1.1)
    with pytest.raises(ValueError, match=r"`nope` is not a variant.*fixed-fraction, hip-travel"):
        gaitopt.optimize(SMALL, speed=1.1, variant="nope")
    # The overrides edit the variant solved (after it is laid over the base), as --set does.
    edited = gaitopt.optimize(SMALL, speed=1.1, variant="fixed-fraction", overrides={"timing.swing_fraction": 0.75})
    cli = json.loads(
        gait("optimize", SMALL, "--variant", "fixed-fraction", "--set", "timing.swing_fraction=0.75", "--speed", "1.1", "--json")
    )
    assert canonical(gaitopt.to_jsonable(edited)) == canonical(cli)
    assert edited["model"]["timing"] == {"closure": "fixed-fraction", "swing_fraction": 0.75}
    plain = gaitopt.optimize(SMALL, speed=1.1, variant="fixed-fraction")
    assert plain["cadence_steps_min"] != edited["cadence_steps_min"]


def test_the_quickstart_runs_from_another_folder(tmp_path, monkeypatch):
    # The run file's linked calibration is read from the run file's folder, not the working one.
    best = "improved.thesis+kuo.fixed-fraction"
    at_root = gaitopt.optimize(str(REPO / "experiments/optimal-gait.json"), speed=1.3, variant=best)
    monkeypatch.chdir(tmp_path)
    elsewhere = gaitopt.optimize(str(REPO / "experiments/optimal-gait.json"), speed=1.3, variant=best)
    assert elsewhere["status"] == "optimal" and 110 < elsewhere["cadence_steps_min"] < 130
    assert canonical(gaitopt.to_jsonable(elsewhere)) == canonical(gaitopt.to_jsonable(at_root))


def test_a_sweep_is_the_same_on_one_and_two_threads():
    one = gaitopt.sweep(SMALL, threads=1)
    two = gaitopt.sweep(SMALL, threads=2)
    assert canonical(one) == canonical(two)
    assert sum(p["status"] == "optimal" for p in one["points"]) >= 4


@pytest.mark.parametrize(
    "edit, path",
    [
        ({"heel_strike": "bounce"}, "heel_strike"),
        ({"toe_off_deg": [10, -9.4]}, "toe_off_deg"),
        ({"knee_friction": "a lot"}, "knee_friction"),
        ({"knee_frictio": 0.05}, "knee_frictio"),
        ({"knee_friction": -1.0}, "knee_friction"),
        ({"variants": [{"name": "a", "cost": ["heel_strike", "bogus"]}]}, "variants[0].cost[1]"),
    ],
)
def test_a_bad_run_file_raises_value_error_naming_the_field(edit, path):
    run = {"body": {"height_m": 1.75, "mass_kg": 70.0}, "speed_m_s": 1.2, **edit}
    with pytest.raises(ValueError, match=path.replace("[", r"\[").replace("]", r"\]")):
        gaitopt.optimize(run)


def test_a_bad_run_file_path_raises_with_the_file_and_field(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"body": {"height_m": 1.75}, "speed_m_s": 1.2}))
    with pytest.raises(ValueError, match=r"bad\.json.*body.*mass_kg"):
        gaitopt.optimize(bad)
    with pytest.raises(TypeError, match="run"):
        gaitopt.optimize(42)


def test_ctrl_c_stops_a_sweep_and_leaves_nothing_half_written(tmp_path):
    out = tmp_path / "sweep"
    # Ctrl-C at an interactive Python: its default handler, even where the tests were started in
    # the background with SIGINT ignored (interrupt_main then does nothing).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(1.0, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            gaitopt.sweep("experiments/optimal-gait.json", out=out)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert not (out / "summary.json").exists(), "an interrupted sweep writes no summary"
    files = [p for p in out.rglob("*") if p.is_file()]
    assert not [p for p in files if ".tmp." in p.name], "no temporary file is left behind"
    for p in files:
        json.loads(p.read_text())  # every point file written is whole
    # The points finished are kept: the same sweep resumes from them.
    assert any(p.suffix == ".json" for p in files)


def test_the_example_runs_and_reports_both_hypotheses():
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "python/examples/cadence_vs_speed.py"], cwd=REPO, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("cadence relative RMSE") == 2
    pathlib.Path(REPO / "cadence_vs_speed.png").unlink(missing_ok=True)


def test_to_mot_writes_what_the_cli_writes_and_stride_frame_reads_the_same_cycle(gait, tmp_path):
    import pandas as pd

    best = "improved.thesis+kuo.periodic"
    gait("optimize", "experiments/optimal-gait.json", "--variant", best, "--speed", "1.3", "--mot", str(tmp_path / "cli.mot"))
    result = gaitopt.optimize("experiments/optimal-gait.json", speed=1.3, variant=best)
    mot, csv = gaitopt.to_mot(result, tmp_path / "py.mot")
    assert pathlib.Path(mot).read_text() == (tmp_path / "cli.mot").read_text()
    assert pathlib.Path(csv).read_text() == (tmp_path / "cli.csv").read_text()
    written = pd.read_csv(csv, comment="#")
    frame = gaitopt.stride_frame(result)
    assert list(frame.columns) == list(written.columns)
    for column in frame.columns:
        if pd.api.types.is_numeric_dtype(frame[column]):
            assert np.allclose(frame[column], written[column], atol=1e-7), column
        else:
            assert list(frame[column]) == list(written[column])
    # The gait cycle runs 0 to 100 % over two steps: the right heel lands at 0 and 100 %.
    assert frame["pct_gait_cycle"].iloc[0] == 0 and frame["pct_gait_cycle"].iloc[-1] == 100
    assert abs(frame["time_s"].iloc[-1] - 120.0 / result["cadence_steps_min"]) < 1e-9
    with pytest.raises(ValueError, match="--mot.*no gait to export"):
        gaitopt.to_mot(gaitopt.optimize(SMALL, speed=0.05, variant="hip-travel"), tmp_path / "none.mot")


def test_trajectory_frame_is_the_swing_with_its_knee_flexion():
    result = gaitopt.shoot("experiments/thesis-example.json")
    frame = gaitopt.trajectory_frame(result)
    assert len(frame) == 101
    assert np.array_equal(frame["time_s"].to_numpy(), result["trajectory"]["time_s"])
    assert np.array_equal(frame["phi_deg"].to_numpy(), result["trajectory"]["angles_deg"][:, 1])
    assert np.allclose(frame["knee_flexion_deg"], frame["phi_deg"] - frame["sigma_deg"], atol=0)
    assert np.array_equal(frame["sigma_rate_deg_s"].to_numpy(), result["trajectory"]["rates_deg_s"][:, 2])


def test_points_frame_has_every_points_csv_column_and_the_grid_fields(gait, tmp_path):
    import pandas as pd

    run = {
        "body": {"height_m": 1.72, "mass_kg": 70.2},
        "anti_gravity": [0.0, 0.2, 0.7],
        "speeds_m_s": [1.2],
        "grid": {"knee_friction": [0.0, 0.05], "anti_gravity[2]": [0.0, 0.6]},
    }
    (tmp_path / "grid.json").write_text(json.dumps(run))
    gait("sweep", str(tmp_path / "grid.json"), "--out", str(tmp_path / "cli"))
    frame = gaitopt.points_frame(gaitopt.sweep(run))
    cli = pd.read_csv(tmp_path / "cli" / "points.csv")
    assert list(frame.columns) == list(cli.columns)
    assert list(frame.columns[:3]) == ["variant", "anti_gravity[2]", "knee_friction"]
    assert sorted(zip(frame["anti_gravity[2]"], frame["knee_friction"])) == [(0.0, 0.0), (0.0, 0.05), (0.6, 0.0), (0.6, 0.05)]
    pd.testing.assert_frame_equal(frame, cli)


def test_calibrate_equals_the_cli_on_a_labs_own_data_set(gait, tmp_path):
    (tmp_path / "lab.csv").write_text("speed_m_s,cadence_steps_min\n1.2,105\n1.25,108\n1.3,111\n")
    run = {
        "body": {"height_m": 1.72, "mass_kg": 70.2},
        "anti_gravity": [0.0, 0.2, 0.7],
        "hip_friction": 0.02,
        "knee_friction": 0.015,
        "timing": {"closure": "hip-travel"},
        "speeds_m_s": [1.2, 1.3],
        "cost": ["heel_strike", "knee_lock", "friction", "kuo_swing"],
        "data_sets": [{"name": "lab", "csv": "lab.csv"}],
        "calibrate": {"coefficient_range": [0.1, 1.0], "scan_points": 3, "tolerance": 0.45, "data": "lab"},
    }
    (tmp_path / "calibrate.json").write_text(json.dumps(run))
    gait("calibrate", str(tmp_path / "calibrate.json"), "--out", str(tmp_path / "cli"))
    cli = json.loads((tmp_path / "cli" / "kuo.json").read_text())
    py = gaitopt.calibrate(tmp_path / "calibrate.json", out=tmp_path / "py")
    assert (tmp_path / "py" / "kuo.json").read_text() == (tmp_path / "cli" / "kuo.json").read_text()
    assert py["data"] == "lab" and py["observations"] == 3
    assert 0.1 <= py["coefficient"] <= 1.0
    assert canonical(py) == canonical(cli)


def test_the_packaged_example_run_files_keep_their_links():
    packaged = pathlib.Path(gaitopt.example("optimal-gait.json"))
    assert packaged != REPO / "experiments/optimal-gait.json"
    assert packaged.read_text() == (REPO / "experiments/optimal-gait.json").read_text()
    best = "improved.thesis+kuo.split"
    a = gaitopt.optimize(str(packaged), speed=1.2, variant=best)
    b = gaitopt.optimize("experiments/optimal-gait.json", speed=1.2, variant=best)
    for r in (a, b):
        del r["provenance"]["run_file"]
    assert canonical(gaitopt.to_jsonable(a)) == canonical(gaitopt.to_jsonable(b))
    with pytest.raises(ValueError, match=r"example: no run file `nope.json`.*optimal-gait.json"):
        gaitopt.example("nope.json")
