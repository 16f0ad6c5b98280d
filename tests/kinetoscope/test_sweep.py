"""kinetoscope.sweep on the serial executor: the table, order-free seeds, errors recorded, resuming
after an interrupt, the progress bar, and bad input (unknown parameter, empty grid, bad scheduler
address, a missing 'cluster' extra)."""

import csv
import io
import json
import sys

import numpy as np
import pytest

from kinematics.errors import (
    KinetoscopeError,
    MissingExtraError,
    SweepError,
    UnknownNameError,
)
from kinetoscope.sweep import File, Sweep, run, task_seed
from kinetoscope.sweep.progress import Progress, format_eta

CALLS = []


def noisy(x, y, seed):
    CALLS.append((x, y))
    return {"value": float(x * y + np.random.default_rng(seed).random()), "label": f"{x}-{y}"}


def sometimes_fails(x):
    if x == 2:
        raise RuntimeError("two is not allowed")
    return {"double": 2 * x}


def with_file(x):
    return {"blob": File(f"x={x}".encode(), ".txt"), "x2": x * x}


def returns_array(x):
    return {"a": np.zeros(3)}


def test_table_csv_json_in_grid_order_with_parameters_seed_outputs(tmp_path):
    s = Sweep(noisy, {"x": [1, 2], "y": [10.0, 20.0, 30.0]}, seed=5)
    res = run(s, tmp_path)
    assert res.computed == 6 and res.skipped == 0 and res.failed == 0
    assert res.columns == ["x", "y", "seed", "value", "label", "error"]
    rows = list(csv.DictReader(io.StringIO((tmp_path / "table.csv").read_text())))
    assert [(int(r["x"]), float(r["y"])) for r in rows] == [(1, 10.0), (1, 20.0), (1, 30.0),
                                                           (2, 10.0), (2, 20.0), (2, 30.0)]
    doc = json.loads((tmp_path / "table.json").read_text())
    for r, j in zip(rows, doc["rows"]):
        # the seed is the sweep's seed mixed with the task's parameters; the value uses it
        seed = task_seed(5, {"x": j["x"], "y": j["y"]})
        assert j["seed"] == int(r["seed"]) == seed
        expect = j["x"] * j["y"] + np.random.default_rng(seed).random()
        assert j["value"] == expect and float(r["value"]) == expect   # CSV floats round-trip exactly
        assert r["error"] == "" and j["error"] is None
    assert res.column("value").dtype == float


def test_seeds_come_from_parameters_not_order(tmp_path):
    cases = [{"x": x, "y": y} for x in (1, 2, 3) for y in (4.0, 5.0)]
    a = run(Sweep(noisy, cases, seed=1), tmp_path / "a")
    b = run(Sweep(noisy, cases[::-1], seed=1), tmp_path / "b")
    key = lambda r: (r["x"], r["y"])
    assert sorted(a.records(), key=key) == sorted(b.records(), key=key)
    c = run(Sweep(noisy, cases, seed=2), tmp_path / "c")
    assert [r["seed"] for r in c.records()] != [r["seed"] for r in a.records()]


def test_a_raising_task_is_recorded_and_the_sweep_goes_on(tmp_path):
    res = run(Sweep(sometimes_fails, {"x": [1, 2, 3]}), tmp_path)
    recs = res.records()
    assert res.failed == 1 and [r["double"] for r in recs] == [2, None, 6]
    assert recs[1]["error"] == "RuntimeError: two is not allowed"
    row = json.loads(next((tmp_path / "rows").glob("*.json")).read_text())
    assert {"key", "params", "seed", "outputs", "error", "traceback"} <= set(row)
    # an output that is not a table cell is that task's error, not the sweep's
    res = run(Sweep(returns_array, {"x": [1]}), tmp_path / "arr")
    assert "array of shape (3,)" in res.records()[0]["error"]


def test_interrupt_then_rerun_computes_only_the_missing_rows(tmp_path):
    s = Sweep(noisy, {"x": [1, 2, 3, 4], "y": [1.0, 2.0]}, seed=3)
    CALLS.clear()

    def stop_after_three(row):
        if len(CALLS) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run(s, tmp_path, on_row=stop_after_three)
    assert len(list((tmp_path / "rows").glob("*.json"))) == 3
    assert not (tmp_path / "table.csv").exists()
    first = list(CALLS)
    CALLS.clear()
    res = run(s, tmp_path)
    assert res.skipped == 3 and res.computed == 5
    assert len(CALLS) == 5 and not set(CALLS) & set(first)
    run(s, tmp_path / "fresh")
    assert (tmp_path / "table.csv").read_bytes() == (tmp_path / "fresh" / "table.csv").read_bytes()
    CALLS.clear()
    again = run(s, tmp_path)
    assert again.computed == 0 and again.skipped == 8 and CALLS == []


def test_failed_rows_are_retried_unless_asked_to_keep_them(tmp_path):
    run(Sweep(sometimes_fails, {"x": [1, 2]}), tmp_path)
    assert run(Sweep(sometimes_fails, {"x": [1, 2]}), tmp_path).computed == 1
    assert run(Sweep(sometimes_fails, {"x": [1, 2]}), tmp_path, retry_failed=False).computed == 0


def test_files_a_task_returns_are_written_beside_the_table(tmp_path):
    res = run(Sweep(with_file, {"x": [3, 4]}), tmp_path)
    for r in res.records():
        assert (tmp_path / r["blob"]).read_bytes() == f"x={r['x']}".encode()
        assert r["blob"].startswith("files/blob-") and r["blob"].endswith(".txt")


def test_progress_bar_counts_done_failed_and_eta():
    buf = io.StringIO()
    bar = Progress("demo", 4, skipped=1, enabled=True, stream=buf)
    bar.update()
    bar.update(failed=True)
    text = bar.line()
    assert "3/4 done" in text and "1 failed" in text and "left" in text
    assert format_eta(75) == "1:15" and format_eta(3700) == "1:01:40" and format_eta(None) == "--:--"


def test_unknown_parameter_name_is_refused_with_a_suggestion():
    with pytest.raises(UnknownNameError, match=r"unknown grid parameter 'yy' \(did you mean 'y'\?\)"):
        Sweep(noisy, {"x": [1], "yy": [2]})
    with pytest.raises(UnknownNameError, match="unknown constant 'z'"):
        Sweep(noisy, {"x": [1], "y": [2]}, constants={"z": 1})
    with pytest.raises(SweepError, match="needs 'y'"):
        Sweep(noisy, {"x": [1]})


def test_empty_grids_and_lists_are_refused():
    for bad, msg in (({}, "grid is empty"), ({"x": []}, "'x' has no values"), ([], "list of parameter sets is empty"),
                     ({"x": [1, 1]}, "lists the value 1 twice"), ({"x": 3}, "must be a list")):
        with pytest.raises(SweepError, match=msg):
            Sweep(sometimes_fails, bad)
    assert issubclass(SweepError, KinetoscopeError)


def test_bad_executor_workers_and_scheduler_address(tmp_path):
    s = Sweep(sometimes_fails, {"x": [1]})
    with pytest.raises(UnknownNameError, match="executor 'dusk'"):
        run(s, tmp_path, executor="dusk")
    with pytest.raises(KinetoscopeError, match="workers"):
        run(s, tmp_path, executor="processes", workers=0)
    with pytest.raises(SweepError, match="not an address"):
        run(s, tmp_path, executor="dask", scheduler="http:/nowhere")


def test_missing_cluster_extra_names_the_pip_command(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    with pytest.raises(MissingExtraError, match=r"pip install 'kinetoscope\[cluster\]'"):
        run(Sweep(sometimes_fails, {"x": [1]}), tmp_path, executor="dask")


def test_processes_rerun_a_dead_workers_task_and_record_one_that_always_kills(tmp_path, monkeypatch):
    from pathlib import Path

    from kinetoscope.sweep import executors

    monkeypatch.syspath_prepend(str(Path(__file__).parent))  # spawned workers import sweep_crash
    import sweep_crash

    monkeypatch.setattr(executors, "MAX_ATTEMPTS", 2)
    flags = tmp_path / "flags"
    flags.mkdir()
    res = run(Sweep(sweep_crash.crash, {"x": [1, 2, 3, 4]}, constants={"flags": str(flags)}),
              tmp_path / "out", executor="processes", workers=2)
    recs = {r["x"]: r for r in res.records()}
    assert (flags / "crashed-2").exists()            # x = 2 did kill its worker once...
    assert recs[2]["square"] == 4 and recs[2]["error"] is None   # ...and was run again
    assert recs[1]["square"] == 1 and recs[4]["square"] == 16
    assert recs[3]["square"] is None and "died 2 times" in recs[3]["error"]


def test_parquet_table_equals_json_rows(tmp_path):
    """With pyarrow (the test extra) the sweep also writes table.parquet; pyarrow reads it back
    with the same columns and values as table.json, errors and all."""
    import pyarrow.parquet as pq  # the reader, an oracle from the test extra
    res = run(Sweep(sometimes_fails, {"x": [1, 2, 3]}, seed=3), tmp_path)
    assert res.failed == 1
    table = pq.read_table(tmp_path / "table.parquet")
    doc = json.loads((tmp_path / "table.json").read_text())
    assert table.column_names == doc["columns"]
    assert table.to_pylist() == doc["rows"]
    assert not list(tmp_path.glob(".*tmp*"))
