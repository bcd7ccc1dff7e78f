"""SIGTERM, SIGINT and SIGKILL on real ``bench`` processes: the previous result survives, nothing
is left half-written, no process is left behind."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bench.flight.experiment import run_scenario

ROOT = Path(__file__).resolve().parents[1]
# A flight case (the simple example flies 400 s in a fraction of a second, compiled): trim,
# linearisation and 160,000 JSBSim steps take several seconds: time to be interrupted.
LONG_SCENARIO = "flying_wing_300_baseline"
LONG = ["--set", "duration_s=2400", "--no-plots"]   # ~10 s of flight at the compiled pace


@pytest.fixture(autouse=True)
def _sigint_as_a_terminal_leaves_it():
    """The bench processes these tests start get SIGINT as a terminal leaves it.  A test run
    started in the background of a script (``pytest &``) inherits SIGINT ignored, and so
    would each bench it starts (Python keeps an inherited ignored SIGINT ignored), which
    then could not be interrupted at all.  A handled signal is reset to default on exec."""
    previous = signal.getsignal(signal.SIGINT)
    if previous == signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    if previous == signal.SIG_IGN:
        signal.signal(signal.SIGINT, previous)


def _bench(*args, **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "bench.cli", *args], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


def _wait_for(predicate, timeout_s: float = 60.0, poll_s: float = 0.05) -> None:
    end = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > end:
            raise AssertionError("timed out waiting for the process to reach the expected state")
        time.sleep(poll_s)


def _flying(out: Path) -> bool:
    """The run holds its lock and has its temporary directory: it is past validation."""
    return any(p.name.startswith(f".{out.name}.tmp-") for p in out.parent.iterdir())


def _session_members(sid: int) -> list[int]:
    pids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[3]) == sid:
                pids.append(int(entry.name))
    return pids


@pytest.fixture
def previous(tmp_path) -> Path:
    """A complete earlier result in the --out the interrupted run will use."""
    out = tmp_path / "out"
    run_scenario("simple_baseline", {"duration_s": 0.5}, out_dir=out, plots=False)
    return out


def _signalled_run(out: Path, sig: int) -> tuple[int, str]:
    proc = _bench("run", LONG_SCENARIO, *LONG, "--out", str(out))
    # polled every 2 ms and sent at once: on a fast machine the assembly can be over within
    # the 50 ms the other waits poll at
    _wait_for(lambda: _flying(out), poll_s=0.002)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    return proc.returncode, err


@pytest.mark.parametrize("sig, status", [(signal.SIGTERM, 143), (signal.SIGINT, 130)], ids=["TERM", "INT"])
def test_signal_before_the_flight_keeps_the_previous_result_and_removes_the_temporary(previous, sig, status):
    before = (previous / "summary.json").read_text()
    code, err = _signalled_run(previous, sig)
    assert "flying" not in err, "the signal came after the flight had started: not what this tests"
    assert code == status and "Traceback" not in err, err
    assert (previous / "summary.json").read_text() == before
    assert not [p for p in previous.parent.iterdir() if ".tmp-" in p.name]


#: Runs the ``bench`` executable with the scenario's assembly replaced by ``sys.argv[1]``:
#: the ways an interrupt during the run's (lazy) imports ended the process, or came out as an error.
INTERRUPT_IN_ASSEMBLY = """\
import os, signal, sys
import bench.flight.experiment as experiment
def interrupted_in_exec(*_):
    # Ctrl-C inside code compiled from a string, as dataclass and namedtuple create while a
    # module imports: CPython marks the interrupt unhandled and, at exit, kills itself with it
    exec("import os, signal\\nos.kill(os.getpid(), signal.SIGINT)\\nwhile True: pass")
def interrupted_extension(*_):
    # what an extension module interrupted while it initialises raises (matplotlib's ft2font)
    raise ImportError("initialization failed") from KeyboardInterrupt()
def interrupted_and_rewrapped(*_):
    # what pydantic-core raises when Ctrl-C lands while it builds a validator: an error of its
    # own, the interrupt only in its message
    try:
        os.kill(os.getpid(), signal.SIGINT)
        while True: pass
    except KeyboardInterrupt:
        pass
    raise RuntimeError("Error building validator: KeyboardInterrupt")
experiment.assemble_named = {"exec": interrupted_in_exec, "extension": interrupted_extension,
                        "rewrapped": interrupted_and_rewrapped}[sys.argv[1]]
sys.argv[1:2] = []
from bench.cli import console_main
console_main()
"""


@pytest.mark.parametrize("where", ["exec", "extension", "rewrapped"])
def test_an_interrupt_inside_an_import_exits_130_with_one_line(previous, tmp_path, where):
    """Ctrl-C during the run's imports (here its assembly): status 130, one line, no traceback,
    the previous result kept; not a process killed by its own SIGINT (-2) or an abort (-6)."""
    before = (previous / "summary.json").read_text()
    (tmp_path / "interrupt_in_assembly.py").write_text(INTERRUPT_IN_ASSEMBLY)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), *(p for p in sys.path if p)])}
    # run with -m, as ``python -m bench.cli``: the way CPython's SIGINT-at-exit shows itself
    out = subprocess.run([sys.executable, "-m", "interrupt_in_assembly", where, "run", "simple_baseline", "--no-plots",
                          "--out", str(previous)], env=env, cwd=ROOT, capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 130, out.stderr
    assert out.stderr.strip() == "bench: interrupted"
    assert (previous / "summary.json").read_text() == before
    assert not [p for p in previous.parent.iterdir() if ".tmp-" in p.name]


#: Runs ``bench run`` in a process that signals itself as the third chunk of its flight
#: returns: a real signal at a known point (two chunks flown whole), whatever the load.
SIGNAL_IN_FLIGHT = """\
import os, signal, sys
import bench.sim.runner as runner
real, calls = runner.fly_sampled, []
def fly_then_signal(*args):
    out = real(*args)
    calls.append(1)
    if len(calls) == 3:
        os.kill(os.getpid(), int(sys.argv[1]))
    return out
runner.fly_sampled = fly_then_signal
from bench.cli import main
sys.exit(main(sys.argv[2:]))
"""


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["INT", "TERM"])
def test_a_long_flight_stopped_midway_keeps_what_was_flown_whole(previous, tmp_path, sig, status):
    """A long flight stopped in its third chunk: its log and summary are the two chunks
    flown whole (interrupted: true), consistent with each other and published in place of
    the previous result; the chunk under way is dropped; the exit status says it stopped."""
    from bench.io.log import load_log
    from bench.sim.sampled_loop import CHUNK_STEPS
    script = tmp_path / "signal_in_flight.py"
    script.write_text(SIGNAL_IN_FLIGHT)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    out = subprocess.run([sys.executable, str(script), str(int(sig)), "run", LONG_SCENARIO, *LONG,
                          "--out", str(previous)], env=env, cwd=ROOT, capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == status and "Traceback" not in out.stderr, out.stderr
    summary = json.loads((previous / "summary.json").read_text())
    assert summary["scenario_name"] == LONG_SCENARIO, out.stderr
    run = summary["run"]
    assert run["interrupted"] is True and not run["departed"]
    log = load_log(previous)
    assert len(log) == run["steps"] == 2 * CHUNK_STEPS
    assert log["time_s"].iloc[-1] == pytest.approx(run["duration_flown_s"])
    assert log[["y", "u", "y_model"]].notna().all().all()       # no half-written row kept
    assert f"kept the {run['duration_flown_s']:g} s flown" in out.stderr
    assert not [p for p in previous.parent.iterdir() if ".tmp-" in p.name]


@pytest.mark.parametrize("argv, written", [
    (["ablate", "flying_wing_600_augmented", "--set", "duration_s=20"], "ablation.json"),
    (["search", "monte_carlo_600", "--requirement", "elevon_off_stop", "--budget", "3", "--set",
      "duration_s=20"], "search.json"),
], ids=["ablate", "search"])
def test_a_study_stopped_in_one_of_its_flights_stops_and_writes_no_result(tmp_path, argv, written):
    """Ctrl-C in the third chunk of a flight (the ablation's shipped variant, the search's
    first candidate): the command stops with 130 and writes no table.  The runner takes the
    interrupt to end the flight, and these two went on with the part flown as if it were the
    flight: the ablation concluded on it and the search judged its robustness and went on,
    each exiting 0 as if nothing had been pressed."""
    script = tmp_path / "signal_in_flight.py"
    script.write_text(SIGNAL_IN_FLIGHT)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, str(script), str(int(signal.SIGINT)), *argv, "--out", str(out)],
                          env=env, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 130 and "Traceback" not in done.stderr, done.stderr
    assert done.stderr.rstrip().endswith("bench: interrupted"), done.stderr
    assert not (out / written).exists()


def test_an_ablation_stopped_in_its_second_variant_keeps_the_previous_ablation_whole(tmp_path):
    """bench ablate --out is published whole: stopped in its second variant's flight, the
    previous ablation is there as it was.  Each variant was published into --out as it was
    flown, so the directory held the new shipped log beside the previous table and the
    previous logs of the other variants (and a lock file per variant)."""
    from bench.cli import main
    out = tmp_path / "abl"
    argv = ["ablate", "flying_wing_600_augmented", "--set", "duration_s=10", "--out", str(out)]
    assert main(argv) == 0
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert {p.name for p in out.iterdir()} == {"ablation.json", "ablation.csv", "ablation.md", "shipped",
                                              "learning_off", "robust_off", "sign_smoothed", "e_mod_off",
                                              "nn_off"}
    script = tmp_path / "signal_in_flight.py"
    script.write_text(SIGNAL_IN_FLIGHT)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    # two chunks a variant: the third is the second variant's first
    done = subprocess.run([sys.executable, str(script), str(int(signal.SIGTERM)), *argv, "--set", "nn.gamma1=2"],
                          env=env, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 143 and "Traceback" not in done.stderr, done.stderr
    assert {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    assert not [p for p in tmp_path.iterdir() if ".tmp-" in p.name]


def test_sigkill_mid_run_keeps_the_previous_result_and_the_next_run_cleans_up(previous):
    before = json.loads((previous / "summary.json").read_text())
    code, _ = _signalled_run(previous, signal.SIGKILL)
    assert code == -signal.SIGKILL
    assert json.loads((previous / "summary.json").read_text()) == before
    assert [p for p in previous.parent.iterdir() if ".tmp-" in p.name]   # left by the killed run
    run_scenario("simple_augmented", {"duration_s": 0.5}, out_dir=previous, plots=False)
    assert not [p for p in previous.parent.iterdir() if ".tmp-" in p.name]
    assert json.loads((previous / "summary.json").read_text())["scenario_name"] == "simple_augmented"


def test_second_writer_into_one_out_is_refused_while_the_first_flies(previous):
    first = _bench("run", LONG_SCENARIO, *LONG, "--out", str(previous))
    try:
        _wait_for(lambda: _flying(previous))
        second = subprocess.run([sys.executable, "-m", "bench.cli", "run", "simple_baseline", "--set",
                                 "duration_s=0.5", "--out", str(previous)], cwd=ROOT, capture_output=True,
                                text=True, timeout=60)
        assert second.returncode == 2 and f"pid {first.pid}" in second.stderr
    finally:
        first.terminate()
        first.communicate(timeout=60)


# Eight cases of 900,000 steps: seconds of work on a fast machine, so that a signal sent a
# second in finds the sweep still flying.
SWEEP = """\
base: simple_augmented
set: {duration_s: 900}
grid: {nn.k_z: [1, 2, 3, 4, 5, 6, 7, 8]}
"""


def test_sigterm_stops_a_parallel_sweep_and_every_process_it_started(tmp_path):
    sweep = tmp_path / "long.yaml"
    sweep.write_text(SWEEP)
    proc = _bench("sweep", str(sweep), "--workers", "2", "--no-progress", "--no-plots",
                  "--out", str(tmp_path / "out"), start_new_session=True)
    # the sweep, two workers and the resource tracker share its session
    _wait_for(lambda: len(_session_members(proc.pid)) >= 4)
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    _wait_for(lambda: not _session_members(proc.pid), timeout_s=15)


def test_a_sigkilled_parallel_sweep_leaves_no_process(tmp_path):
    """SIGKILL gives the command no chance to stop its workers: the kernel stops them as
    their parent goes (the resource tracker, held open by them, then goes too)."""
    sweep = tmp_path / "long.yaml"
    sweep.write_text(SWEEP)
    proc = _bench("sweep", str(sweep), "--workers", "2", "--no-progress", "--no-plots",
                  "--out", str(tmp_path / "out"), start_new_session=True)
    _wait_for(lambda: len(_session_members(proc.pid)) >= 4)
    time.sleep(1.0)                                   # the workers are flying their cases
    proc.kill()
    proc.communicate(timeout=60)
    _wait_for(lambda: not _session_members(proc.pid), timeout_s=15)


def test_sigterm_stops_a_serial_sweep_and_keeps_finished_cases(tmp_path):
    sweep = tmp_path / "long.yaml"
    sweep.write_text(SWEEP)
    out = tmp_path / "out"
    proc = _bench("sweep", str(sweep), "--workers", "1", "--no-progress", "--no-plots", "--out", str(out))
    _wait_for(lambda: (out / "cases").is_dir() or out.is_dir())
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143 and "Traceback" not in err
    assert not list(out.rglob(".*.tmp"))
    # said as every command says it (it said 'interrupted' for a SIGTERM), with what was kept
    assert "bench sweep: stopped; " in err, err
    assert err.rstrip().endswith(": run the same command again to resume\nbench: terminated"), err


def test_an_evaluation_stopped_midway_says_how_to_go_on_and_goes_on(tmp_path):
    """SIGTERM once a job is written: the finished jobs are kept and the message says so;
    the same command then resumes from them and finishes."""
    out = tmp_path / "ev"
    args = ("evaluate", "simple_augmented", "--quick", "--workers", "1", "--quiet", "--draws", "0",
            "--search-runs", "0", "--set", "duration_s=20", "--out", str(out))
    proc = _bench(*args)
    _wait_for(lambda: len(list((out / "parts").rglob("*.json"))) >= 1, timeout_s=120)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143 and "Traceback" not in err
    assert f"the jobs finished are kept in {out / 'parts'}: run the same command again" in err
    again = subprocess.run([sys.executable, "-m", "bench.cli", *(a for a in args if a != "--quiet")],
                           cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0 and "already done" in again.stderr


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["INT", "TERM"])
def test_reproduce_stopped_while_its_workers_start_says_one_line_and_leaves_nothing(tmp_path, sig, status):
    """Ctrl-C (to the whole process group, as a terminal sends it) or SIGTERM while the
    workers are still importing: no worker's traceback, no process, no report left."""
    out = tmp_path / "rep"
    proc = _bench("reproduce", "--workers", "2", "--set", "duration_s=1", "--out", str(out),
                  start_new_session=True)
    # the command, the resource tracker and a worker: the workers are importing
    _wait_for(lambda: len(_session_members(proc.pid)) >= 3)
    if sig == signal.SIGINT:
        os.killpg(proc.pid, sig)
    else:
        proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == status and "Traceback" not in err, err
    _wait_for(lambda: not _session_members(proc.pid), timeout_s=30)
    assert not out.exists()


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_a_signal_as_the_workers_are_started_reaches_the_command_and_no_worker_fails(tmp_path, sig):
    """Workers are started with SIGINT ignored, so that a Ctrl-C to the process group is
    the command's alone; a Ctrl-C or SIGTERM that comes in that moment must be held for
    the command and raised once the workers are started, not lost, and no worker may be
    left half-started (it would fail loudly, reading what its parent had not sent)."""
    script = tmp_path / "spawn.py"
    script.write_text(
        "import os, signal, sys\n"
        "import multiprocessing.util as util\n"
        "from multiprocessing import forkserver\n"
        "real = util.spawnv_passfds\n"
        "def spawn(path, args, passfds):\n"
        "    pid = real(path, args, passfds)\n"
        "    if any(b'spawn_main' in os.fsencode(a) for a in args):\n"
        f"        os.kill(os.getpid(), signal.{sig})     # as a worker is spawned\n"
        "    return pid\n"
        "util.spawnv_passfds = spawn\n"
        "real_fork = forkserver.connect_to_new_process\n"
        "def fork(fds):\n"
        "    out = real_fork(fds)\n"
        f"    os.kill(os.getpid(), signal.{sig})         # as the fork server forks a worker\n"
        "    return out\n"
        "forkserver.connect_to_new_process = fork\n"
        "def stop(*_):\n"
        "    raise SystemExit('terminated')\n"
        "from bench.parallel.workers import worker_pool\n"
        "if __name__ == '__main__':\n"
        "    signal.signal(signal.SIGTERM, stop)\n"
        "    try:\n"
        "        with worker_pool(2):\n"
        "            print('lost')\n"
        "    except (KeyboardInterrupt, SystemExit):\n"
        "        print('interrupted')\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    out = subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True,
                         timeout=120, check=True)
    assert out.stdout.strip() == "interrupted", out.stderr
    assert "Traceback" not in out.stderr, out.stderr
