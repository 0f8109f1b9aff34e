"""prepare, shear and analyze from Python write the same files, bit for bit, as the CLI with
the same scene and seed; Run.series is series.csv; the objects show the files' values."""

from __future__ import annotations

import csv
import json
import threading
import time

import numpy as np
import pytest

import softdyn


def same_bytes(a, b):
    return a.read_bytes() == b.read_bytes()


def test_prepare_writes_the_cli_packing_bit_for_bit(pair):
    py, cli = pair["base"] / "py", pair["base"] / "cli"
    assert same_bytes(py / "packing.json", cli / "packing.json")


@pytest.mark.parametrize("name", ["series.csv", "final.json", "checkpoint.json"])
def test_shear_writes_the_cli_run_bit_for_bit(pair, name):
    py, cli = pair["base"] / "py" / "run", pair["base"] / "cli" / "run"
    assert same_bytes(py / name, cli / name)


def test_run_series_is_the_csv(pair):
    run = pair["run"]
    with open(run.path / "series.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    series = run.series
    assert list(series) == header
    for k, name in enumerate(header):
        col = series[name]
        assert col.dtype == np.float64 and col.shape == (len(body),)
        assert col.tolist() == [float(r[k]) for r in body]


def test_run_to_pandas_is_the_series(pair):
    pytest.importorskip("pandas")
    df = pair["run"].to_pandas()
    series = pair["run"].series
    assert list(df.columns) == list(series)
    assert np.array_equal(df["gamma"].to_numpy(), series["gamma"])


def test_analyze_is_the_cli_analysis(pair):
    a = softdyn.analyze(pair["run"], write=False)
    b = json.loads((pair["base"] / "cli" / "run" / "analysis.json").read_text())
    assert a.pop("source").endswith("py/run/series.csv")
    assert b.pop("source").endswith("cli/run/series.csv")
    assert a == b
    assert pair["run"].analyze(write=False)["state"] == a["state"]


def test_the_run_and_its_states_show_the_files(pair):
    run = pair["run"]
    record = json.loads((run.path / "run.json").read_text())
    assert run.record == record
    assert run.stop_reason == record["stop_reason"] == "time-limit"
    assert run.finished and run.scene == pair["packing"].scene
    final = run.final_state
    assert final.kind == "final" and final.time == record["time"]
    assert softdyn.load(run.path / "final.json").cell.strain == final.cell.strain
    assert run.checkpoint.kind == "checkpoint"


def test_a_packing_shows_its_state_file(pair):
    p = pair["packing"]
    raw = json.loads((pair["base"] / "py" / "packing.json").read_text())
    assert p.n == 60 and p.kind == "packing"
    assert p.positions.shape == (60, 3) and p.radii.shape == (60,)
    assert p.positions.tolist() == [q["position"] for q in raw["particles"]]
    assert p.radii.tolist() == [q["radius"] for q in raw["particles"]]
    c = raw["cell"]
    assert p.cell.sides == (c["lx"], c["height"], c["lz"])
    assert p.pairs["gap"].tolist() == [q["gap"] for q in raw["pairs"]]
    s = p.summary
    assert s["n"] == 60 and 0.4 < s["packing_fraction"] < 0.7 and s["coordination"] > 4
    # The summary of the same file read back is computed from the state: the same numbers.
    assert softdyn.load(pair["base"] / "py" / "packing.json").summary == s
    assert p.preparation["steps"] > 0


def test_a_packing_saved_again_is_the_same_file(pair, tmp_path):
    pair["packing"].save(tmp_path / "again.json")
    assert same_bytes(tmp_path / "again.json", pair["base"] / "py" / "packing.json")


def test_a_tiled_packing_is_the_cli_replica(pair, cli, tmp_path):
    big = pair["packing"].tile(2)
    assert big.n == 8 * pair["packing"].n and big.path is None
    assert big.cell.sides == tuple(2 * x for x in pair["packing"].cell.sides)
    s, t = pair["packing"].summary, big.summary
    assert t["pairs"] == 8 * s["pairs"] and t["packing_fraction"] == pytest.approx(s["packing_fraction"], rel=1e-12)
    big.save(tmp_path / "py.json")
    cli("tile", "--packing", pair["base"] / "py" / "packing.json", "--copies", "2", "--out", tmp_path / "cli.json")
    assert same_bytes(tmp_path / "py.json", tmp_path / "cli.json")
    with pytest.raises(softdyn.StateError, match="--copies must be between 1 and 64"):
        pair["packing"].tile(0)


def test_a_folder_with_a_run_is_refused_and_a_finished_run_not_resumed(pair):
    with pytest.raises(softdyn.RunError, match="already holds a run"):
        softdyn.shear(pair["packing"], pair["run"].path)
    with pytest.raises(softdyn.RunError, match="finished run"):
        softdyn.resume(pair["run"])


def test_shear_releases_the_gil(pair, tmp_path):
    done = {}

    def work():
        done["run"] = softdyn.shear(
            pair["packing"], tmp_path / "run", t_max=4.0, progress=False
        )

    t = threading.Thread(target=work)
    t0 = time.monotonic()
    t.start()
    ticks = 0
    while t.is_alive():
        ticks += 1
        time.sleep(0.001)
    elapsed = time.monotonic() - t0
    t.join()
    # With the GIL held for the whole call this loop would not run until the end.
    assert elapsed > 0.05 and ticks > 20, (elapsed, ticks)
    assert done["run"].finished


@pytest.mark.parametrize(
    "keys, flags",
    [
        # Strain 2 (the demo's stop_strain) at t = 4: a steady window after the transient.
        ({"shear_rate": 0.5, "t_max": 5.0}, ["--shear-rate", 0.5, "--t-max", 5.0]),
        # Period 1.05 t_St: three cycles after the first.
        (
            {"amplitude": 0.02, "omega": 6.0, "t_max": 4.0},
            ["--amplitude", 0.02, "--omega", 6.0, "--t-max", 4.0],
        ),
    ],
)
def test_the_other_protocols_pass_through_as_their_scene_keys(pair, cli, tmp_path, keys, flags):
    packing = pair["base"] / "py" / "packing.json"
    run = softdyn.shear(softdyn.load(packing), tmp_path / "py", progress=False, **keys)
    cli("shear", "--packing", packing, "--out", tmp_path / "cli", *flags)
    for name in ["series.csv", "final.json"]:
        assert same_bytes(run.path / name, tmp_path / "cli" / name), name
    assert run.scene.kind in ("rate", "oscillatory")
    cli("analyze", tmp_path / "cli")
    a = softdyn.analyze(run, write=False)
    b = json.loads((tmp_path / "cli" / "analysis.json").read_text())
    a.pop("source"), b.pop("source")
    assert a == b
    with pytest.raises(softdyn.SceneError, match="protocol.tau"):
        softdyn.shear(softdyn.load(packing), tmp_path / "bad", tau=0.3, **keys)


def test_a_massless_adaptive_shear_is_the_cli_run(pair, cli, tmp_path):
    """``massless=True, preset="adaptive"`` is ``--massless --preset adaptive``: the same bytes,
    the step taken in the series, the controller's counts in run.json."""
    packing = pair["base"] / "py" / "packing.json"
    keys = {"preset": "adaptive", "t_max": 1.0}
    run = softdyn.shear(softdyn.load(packing), tmp_path / "py", progress=False, massless=True, **keys)
    cli("shear", "--packing", packing, "--out", tmp_path / "cli", "--massless", "--preset",
        "adaptive", "--t-max", 1.0)
    for name in ["series.csv", "final.json"]:
        assert same_bytes(run.path / name, tmp_path / "cli" / name), name
    record = json.loads((run.path / "run.json").read_text())
    assert record["step_control"]["accepted"] == record["steps"] > 0
    assert "dt" in (run.path / "series.csv").read_text().splitlines()[0].split(",")
    with pytest.raises(softdyn.SceneError, match="material.ti"):
        softdyn.shear(softdyn.load(packing), tmp_path / "bad", progress=False, **keys)
