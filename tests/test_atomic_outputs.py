"""Output directories are published whole (bench.io.outdir): in-process checks of each behaviour."""

from __future__ import annotations

import json
import os
import re
import stat

import pytest

from bench.cli import main
from bench.errors import OutputDirError
from bench.flight.experiment import run_scenario
from bench.io.outdir import DirLock, check_out_dir, publish_dir


def _fill(path, names):
    for name in names:
        (path / name).write_text(name)


def test_a_new_result_replaces_every_file_of_the_old_one(tmp_path):
    out = tmp_path / "out"
    with publish_dir(out) as pub:
        _fill(pub.path, ["summary.json", "elevon.png"])
    with publish_dir(out) as pub:
        _fill(pub.path, ["summary.json"])
    assert sorted(p.name for p in out.iterdir()) == ["summary.json"]


def test_an_exception_mid_write_leaves_the_previous_result_whole(tmp_path):
    out = tmp_path / "out"
    with publish_dir(out) as pub:
        _fill(pub.path, ["summary.json", "log.parquet"])
    with pytest.raises(KeyboardInterrupt):
        with publish_dir(out) as pub:
            (pub.path / "summary.json").write_text("half")
            raise KeyboardInterrupt
    assert (out / "summary.json").read_text() == "summary.json" and (out / "log.parquet").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == [".out.lock", "out"]


def test_an_out_that_is_a_symbolic_link_replaces_what_it_names_and_keeps_the_link(tmp_path):
    """``--out runs/latest``, a link to a run: the swap replaced the link itself by a new
    directory, so the link was gone and the run it named kept the old result."""
    target, link = tmp_path / "2026-12-21", tmp_path / "latest"
    run_scenario("simple_baseline", {"duration_s": 0.2}, out_dir=target, plots=False)
    link.symlink_to(target.name)
    run_scenario("simple_augmented", {"duration_s": 0.2}, out_dir=link, plots=False)
    assert link.is_symlink() and link.resolve() == target.resolve()
    assert json.loads((target / "summary.json").read_text())["scenario_name"] == "simple_augmented"
    assert not [p for p in tmp_path.iterdir() if ".tmp-" in p.name or ".old-" in p.name]


def test_a_discarded_publication_writes_nothing(tmp_path):
    with publish_dir(tmp_path / "out") as pub:
        _fill(pub.path, ["summary.json"])
        pub.discard()
    assert not (tmp_path / "out").exists()


def test_a_second_writer_is_refused_while_the_lock_is_held(tmp_path):
    with DirLock(tmp_path / "out"):
        with pytest.raises(OutputDirError, match=f"pid {os.getpid()}"):
            with publish_dir(tmp_path / "out"):
                pass


def test_stale_temporaries_of_a_killed_writer_are_removed_by_the_next(tmp_path):
    stale = tmp_path / ".out.tmp-12345-abcd"
    stale.mkdir()
    (stale / "log.parquet").write_text("partial")
    with publish_dir(tmp_path / "out") as pub:
        _fill(pub.path, ["summary.json"])
    assert not stale.exists()


def test_a_previous_copy_left_between_two_renames_is_restored(tmp_path):
    old = tmp_path / ".out.old-12345"
    old.mkdir()
    (old / "summary.json").write_text("previous")
    with publish_dir(tmp_path / "out") as pub:
        pub.discard()
    assert (tmp_path / "out" / "summary.json").read_text() == "previous"


def test_run_files_get_the_users_umask(tmp_path):
    previous = os.umask(0o022)
    try:
        run_scenario("simple_baseline", {"duration_s": 0.2}, out_dir=tmp_path / "run", plots=False)
    finally:
        os.umask(previous)
    modes = {p.name: stat.S_IMODE(p.stat().st_mode) for p in (tmp_path / "run").iterdir()}
    assert modes == {"log.parquet": 0o644, "summary.json": 0o644}
    assert stat.S_IMODE((tmp_path / "run").stat().st_mode) == 0o755


def test_a_foreign_directory_is_never_replaced(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(OutputDirError, match="does not look like a bench output"):
        check_out_dir(tmp_path)


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write anywhere")
def test_an_unwritable_parent_is_refused(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    with pytest.raises(OutputDirError, match="no permission"):
        check_out_dir(locked / "out")


@pytest.fixture
def read_only_fs(tmp_path):
    """A directory on a read-only file system (a tmpfs mounted ``ro``, where this process may)."""
    import subprocess
    where = tmp_path / "ro"
    where.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(where)],
                             capture_output=True)
    if mounted.returncode != 0:
        pytest.skip("cannot mount a read-only file system here")
    yield where
    subprocess.run(["umount", str(where)], check=True)


@pytest.mark.parametrize("argv", [["run", "simple_baseline", "--out", "{ro}/run"],
                                  ["export", "{run}", "--format", "csv", "--out", "{ro}/log.csv"],
                                  ["view", "{run}", "--out", "{ro}/view.html"]], ids=["run", "export", "view"])
def test_an_out_on_a_read_only_file_system_is_refused_before_the_work(tmp_path, read_only_fs, argv, capsys):
    """Said as such, with the bad-input status: ``bench export`` and ``bench view`` found it
    only as their temporary file failed (status 1, naming the temporary), and every command
    said 'no permission'."""
    run = tmp_path / "done"
    run_scenario("simple_baseline", {"duration_s": 0.2}, out_dir=run, plots=False)
    assert main([a.format(ro=read_only_fs, run=run) for a in argv]) == 2
    err = capsys.readouterr().err
    assert f"{read_only_fs} is on a read-only file system" in err and ".tmp" not in err, err


def test_bad_out_is_refused_before_the_scenario_is_flown(tmp_path, capsys, monkeypatch):
    """--out is checked first: a scenario that would take long is never started."""
    import bench.flight.experiment
    monkeypatch.setattr(bench.flight.experiment, "_fly", lambda *a: pytest.fail("flew"))
    (tmp_path / "file").write_text("x")
    assert main(["run", "simple_augmented", "--out", str(tmp_path / "file" / "run")]) == 2
    assert "is a file" in capsys.readouterr().err


def test_compare_publishes_its_directory_whole(tmp_path, capsys):
    for name, scenario in (("a", "simple_baseline"), ("b", "simple_augmented")):
        run_scenario(scenario, {"duration_s": 0.5}, out_dir=tmp_path / name, plots=False)
    out = tmp_path / "cmp"
    out.mkdir()
    (out / "overlay_stale.png").write_text("from an older comparison")
    assert main(["compare", str(tmp_path / "a"), str(tmp_path / "b"), "--no-plots", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["metrics.csv", "metrics.md"]


def _output(path, kind):
    """A directory holding the top-level entries of an output of ``kind``."""
    entries = {"run": ["log.parquet", "summary.json"], "sweep": ["cases/", "results.parquet"],
               "comparison": ["metrics.csv", "metrics.md"], "evaluation": ["scorecard.json", "parts/"],
               "reproduce": ["report.md"], "search": ["search.json"]}[kind]
    path.mkdir()
    for name in entries:
        (path / name.rstrip("/")).mkdir() if name.endswith("/") else (path / name).write_text(name)
    return path


@pytest.mark.parametrize("held, writer, replace, named", [
    ("sweep", "run", True, "a sweep (cases, results.parquet); a run would replace it whole"),
    ("run", "comparison", True, "a run (log.parquet, summary.json); a comparison would replace it whole"),
    ("evaluation", "reproduce", True, "an evaluation (scorecard.json, parts); a reproduce report would"),
    ("reproduce", "run", True, "a reproduce report (report.md); a run would replace it whole"),
    ("run", None, False, "a run (log.parquet, summary.json); this command would write its files among"),
    ("comparison", None, False, "a comparison (metrics.csv, metrics.md); this command would write"),
])
def test_an_output_of_another_kind_is_neither_replaced_nor_written_into(tmp_path, held, writer, replace,
                                                                       named):
    out = _output(tmp_path / "out", held)
    with pytest.raises(OutputDirError, match=re.escape(f"--out {out}: holds {named}")):
        check_out_dir(out, replace=replace, kind=writer)


@pytest.mark.parametrize("held, writer, replace", [
    ("run", "run", True), ("sweep", None, False), ("evaluation", None, False),
    ("comparison", "comparison", True), ("sweep", None, True)])
def test_an_output_of_the_same_kind_may_be_replaced_or_written_into_as_before(tmp_path, held, writer,
                                                                             replace):
    out = _output(tmp_path / "out", held)
    assert check_out_dir(out, replace=replace, kind=writer) == out


@pytest.mark.parametrize("held, argv, named", [
    ("evaluation", ["sweep", "{sweep}", "--no-progress"], "an evaluation (scorecard.json, parts); a sweep would"),
    ("search", ["sweep", "{sweep}", "--no-progress"], "a worst-case search (search.json); a sweep would"),
    ("sweep", ["evaluate", "simple_augmented", "--quick", "--quiet"], "a sweep (cases, results.parquet); an "
     "evaluation would"),
    ("evaluation", ["search", "monte_carlo_600", "--requirement", "alpha_band", "--budget", "1"],
     "an evaluation (scorecard.json, parts); a worst-case search would"),
], ids=["sweep-into-evaluation", "sweep-into-search", "evaluate-into-sweep", "search-into-evaluation"])
def test_sweep_evaluate_and_search_refuse_each_others_directory_before_flying(tmp_path, capsys, monkeypatch,
                                                                              held, argv, named):
    """The three commands that write into their directory wrote among another one's files
    (a sweep's cases and table beside a scorecard, a search's case beside a sweep's): each now
    names the kind it writes, as bench run and compare do."""
    import bench.flight.experiment
    monkeypatch.setattr(bench.flight.experiment, "_fly", lambda *a, **k: pytest.fail("flew"))
    out = _output(tmp_path / "held", held)
    before = sorted(p.name for p in out.iterdir())
    sweep_file = tmp_path / "grid.yaml"
    sweep_file.write_text("base: simple_baseline\nset: {duration_s: 0.2}\ngrid: {nn.k_z: [1, 2]}\n")
    assert main([a.format(sweep=sweep_file) for a in argv] + ["--out", str(out)]) == 2
    assert f"--out {out}: holds {named} be written among its files" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == before


def test_run_and_sweep_refuse_each_others_directory_before_flying(tmp_path, capsys, monkeypatch):
    import bench.flight.experiment
    sweep, run = _output(tmp_path / "sweep", "sweep"), _output(tmp_path / "run", "run")
    monkeypatch.setattr(bench.flight.experiment, "_fly", lambda *a, **k: pytest.fail("flew"))
    assert main(["run", "simple_baseline", "--out", str(sweep)]) == 2
    assert f"--out {sweep}: holds a sweep (cases, results.parquet); a run would" in capsys.readouterr().err
    assert sorted(p.name for p in sweep.iterdir()) == ["cases", "results.parquet"]
    sweep_file = tmp_path / "grid.yaml"
    sweep_file.write_text("base: simple_baseline\nset: {duration_s: 0.2}\ngrid: {nn.k_z: [1, 2]}\n")
    assert main(["sweep", str(sweep_file), "--out", str(run), "--workers", "1", "--no-progress"]) == 2
    assert f"--out {run}: holds a run (log.parquet, summary.json)" in capsys.readouterr().err
    assert sorted(p.name for p in run.iterdir()) == ["log.parquet", "summary.json"]


def test_json_is_written_strict_with_null_for_every_non_finite_float(tmp_path):
    import json
    from pathlib import Path

    import numpy as np
    from bench.io.atomic_files import strict_json, write_json
    obj = {"nan": float("nan"), "inf": [np.inf, np.float64(-np.inf)], "array": np.array([1.5, np.nan]),
           "nested": ({"x": np.float32("nan"), "n": np.int64(3)},), "path": Path("a/b"), "ok": 0.25}
    expected = {"nan": None, "inf": [None, None], "array": [1.5, None], "nested": [{"x": None, "n": 3}],
                "path": "a/b", "ok": 0.25}
    assert json.loads(strict_json(obj)) == expected
    write_json(tmp_path / "x.json", obj)
    assert "NaN" not in (tmp_path / "x.json").read_text() and "Infinity" not in (tmp_path / "x.json").read_text()
    assert json.loads((tmp_path / "x.json").read_text()) == expected
