"""Exit statuses of the CLI that are not bad input: departed runs, a dead worker, --version, broken pipes,
the no-trim outcome of a sweep, and that our own bugs still show their traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from bench.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_a_departed_run_exits_1_and_writes_its_log(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["run", "simple_augmented", "--set", "duration_s=5", "--set", "nn.gamma1=1e9",
                 "--no-plots", "--out", str(out)])
    assert code == 1 and "DEPARTED" in capsys.readouterr().out
    assert (out / "summary.json").is_file()


def test_run_help_documents_the_departed_status(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    assert "1 departed" in capsys.readouterr().out


def test_version_names_the_distribution(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0 and "nn-augmentation-bench" in capsys.readouterr().out


def test_a_bug_while_assembling_keeps_its_traceback(monkeypatch):
    """Only ValueErrors of assembly are the scenario's fault; anything else is ours."""
    import bench.flight.experiment
    def broken(scenario):
        raise KeyError("a bug")
    monkeypatch.setattr(bench.flight.experiment, "assemble", broken)
    with pytest.raises(KeyError):
        main(["run", "simple_baseline", "--no-plots"])


def test_list_into_a_closed_pipe_exits_quietly():
    proc = subprocess.Popen([sys.executable, "-m", "bench.cli", "list"], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.close()   # like `| head -0`: the reader is gone before the first line
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 141 and err == ""


def test_extends_a_shipped_scenario_by_name_from_anywhere(tmp_path):
    from bench.config.scenario import load_scenario
    mine = tmp_path / "mine.yaml"
    mine.write_text("extends: simple_augmented\nnn: {gamma1: 50}\n")
    scenario, _ = load_scenario(mine)
    assert scenario.nn.gamma1 == 50 and scenario.nn.enabled


def test_an_untrimmable_sweep_point_is_a_no_trim_outcome_and_exit_0(tmp_path, capsys):
    sweep = tmp_path / "s.yaml"
    sweep.write_text("base: flying_wing_300_baseline\nset: {duration_s: 0.05}\n"
                     "cases: [{plant.speed_fps: 300}, {plant.speed_fps: 50}]\n")
    code = main(["sweep", str(sweep), "--workers", "1", "--no-progress", "--no-plots",
                 "--out", str(tmp_path / "out")])
    assert code == 0 and "1 cannot be trimmed, 0 failed" in capsys.readouterr().out


def test_importing_the_schema_imports_neither_jsbsim_numba_nor_pandas():
    code = ("import sys, bench.config.scenario, bench.cli; "
            "print([m for m in ('jsbsim', 'numba', 'pandas') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_a_worker_that_dies_during_reproduce_is_one_line_exit_1_and_nothing_written(tmp_path, capsys):
    """A worker killed mid-job (as by the out-of-memory killer) breaks the pool: the command
    says so in one line, exits 1 and leaves --out as it was (here: absent)."""
    from worker_killer import kill_a_worker_soon

    out = tmp_path / "rep"
    killer = kill_a_worker_soon()
    code = main(["reproduce", "--cases", "simple", "--workers", "2", "--out", str(out)])
    killer.join(timeout=5)
    err = capsys.readouterr().err
    assert code == 1
    assert "a worker process died" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_a_full_disk_is_one_line_status_1_and_publishes_nothing(tmp_path, capsys, monkeypatch):
    """ENOSPC while a run writes its files: one line naming the file system's complaint, status
    1, and no output directory (it is published whole or not at all)."""
    import errno
    import os
    from bench.io import atomic_files

    def full(*args, dir=None, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(dir))
    monkeypatch.setattr(atomic_files.tempfile, "mkstemp", full)
    out = tmp_path / "run"
    code = main(["run", "simple_baseline", "--set", "duration_s=0.5", "--no-plots", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 1, err
    errors = [line for line in err.splitlines() if line.startswith("bench: error:")]
    assert len(errors) == 1 and "No space left on device" in errors[0] and "Traceback" not in err
    assert not out.exists()
    assert not [p for p in tmp_path.iterdir() if ".tmp-" in p.name or ".old-" in p.name]


def test_a_full_disk_under_view_is_the_same_status_1_as_under_run(tmp_path, capsys, monkeypatch):
    """bench view refuses an --out that takes no file (exit 2), but a full disk is the machine's
    and gets the status every command gives it."""
    import errno
    import os
    from bench.flight.experiment import run_scenario
    from bench.io import atomic_files
    run = tmp_path / "r"
    run_scenario("simple_baseline", {"duration_s": 0.2}, out_dir=run, plots=False)

    def full(*args, dir=None, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(dir))
    monkeypatch.setattr(atomic_files.tempfile, "mkstemp", full)
    code = main(["view", str(run), "--out", str(tmp_path / "v.html")])
    err = capsys.readouterr().err
    assert code == 1, err
    assert "No space left on device" in err and "Traceback" not in err and not (tmp_path / "v.html").exists()


@pytest.mark.parametrize("argv", [["run", "simple_baseline", "--set", "duration_s=0.5", "--no-plots"],
                                  ["view", "{run}"]])
def test_an_out_where_the_file_system_takes_no_files_is_bad_input(argv, tmp_path, capsys):
    """``--out`` under /proc: refused in one line naming --out (root may pass the permission check
    and still get no file there)."""
    from bench.flight.experiment import run_scenario
    run = tmp_path / "r"
    run_scenario("simple_baseline", {"duration_s": 0.2}, out_dir=run, plots=False)
    code = main([a.format(run=run) for a in argv] + ["--out", "/proc/bench_out_test"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert "--out /proc/bench_out_test" in err and "Traceback" not in err


def test_more_workers_than_cores_is_warned_of_and_none_refused(tmp_path, capsys, monkeypatch):
    """--workers is checked once for every command that takes it: 0 is refused (each command
    had its own check and wording), and more than the cores is warned of (600 for a 600-case
    sweep started 600 processes on 2 cores, each with its own JSBSim)."""
    from bench.cli import main
    import bench.parallel.workers as workers
    monkeypatch.setattr(workers, "default_workers", lambda: 2)
    for command in (["sweep", "envelope"], ["evaluate", "simple_augmented"], ["reproduce"]):
        assert main([*command, "--workers", "0", "--out", str(tmp_path / "o")]) == 2
        assert "--workers 0: expected 1 or more" in capsys.readouterr().err
    assert main(["sweep", "envelope", "--workers", "3", "--dry-run", "--out", str(tmp_path / "d")]) == 0
    assert ("bench: warning: --workers 3 is more than the 2 cores this process may use"
            in capsys.readouterr().err)
