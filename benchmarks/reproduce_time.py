"""Wall time of ``bench reproduce`` warm and on an empty numba cache, and where it goes.

Run: ``python benchmarks/reproduce_time.py`` (numbers in its output; nothing is asserted).
``--breakdown-only`` skips the timed commands and prints only the breakdown.
``--warm N`` instead times N warm runs of ``bench reproduce`` and prints each, the median
and the spread (on a machine shared with other work, single runs say little).
``--against REV`` instead alternates ``bench reproduce`` between a git worktree of ``REV``
and this tree and prints the median ratio of back-to-back runs: on a machine whose speed
drifts (this one's by 15-30 % over minutes), that ratio says what a change did.

The timed commands run in subprocesses, as a user would run them.  The cold cases point
``NUMBA_CACHE_DIR`` at a fresh temporary directory, so numba compiles everything as on a
first run after an install, without touching the project's own cache.

The breakdown runs ``reproduce(workers=1)`` in this process with a timer around each
part (:data:`PARTS`).  A part's time is *exclusive*: a part called inside another (the
plant build inside the design, a view inside the figures) is counted only as itself.
The jobs' times (:data:`JOBS`) are inclusive.  On a machine shared with other work,
compare numbers taken back to back.
"""

from __future__ import annotations

import argparse
import collections
import functools
import importlib
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: part -> the functions (module, name) whose time is that part's
PARTS = {
    "scenario load (YAML, validation)": [("bench.config.scenario", "load_scenario")],
    "plant build + trim (JSBSim)": [("bench.flight.build", "build_plant")],
    "controller design (linearise, Lyapunov)": [("bench.flight.build", "assemble")],
    "simulation": [("bench.sim.runner", "run_closed_loop")],
    "metrics + assumptions": [("bench.analysis.metrics", "run_metrics"),
                              ("bench.analysis.assumptions", "theorem_assumptions")],
    "provenance (versions, git)": [("bench.io.provenance", "git_revision"),
                                   ("bench.io.provenance", "package_versions")],
    "log frame + write (parquet, json)": [("bench.io.log", "result_frame"), ("bench.io.log", "write_log"),
                                          ("bench.io.atomic_files", "write_json")],
    "matplotlib figures": [("bench.figures.plots", "write_run_figures"),
                           ("bench.figures.compare_plots", "write_overlay_figures")],
    "interactive views (Bokeh page)": [("bench.figures.html_view", "write_view")],
    "comparison tables": [("bench.analysis.compare", "metrics_table"), ("bench.analysis.compare", "write_table")],
    "report (verdicts, markdown, html)": [("bench.report.verdicts", "evaluate_claims"),
                                          ("bench.report.render", "render_report"),
                                          ("bench.report.render", "write_html")],
}
#: job -> the function that runs it (module, name)
JOBS = {
    "case (run_case)": ("bench.report.cases", "run_case"),
    "ablation variant (ablate_variant)": ("bench.report.cases", "ablate_variant"),
    "ablation conclusion (finish_ablation)": ("bench.report.cases", "finish_ablation"),
    "comparison (compare_case_runs)": ("bench.report.cases", "compare_case_runs"),
}


def timed(argv: list[str], env: dict | None = None) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "bench.cli", *argv], cwd=ROOT, env=env, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def _replace_everywhere(module: str, name: str, wrapper_of) -> None:
    """Replace ``module.name`` by ``wrapper_of(it)`` in every loaded ``bench`` module that
    holds it (``from x import f`` copies the reference)."""
    original = getattr(importlib.import_module(module), name)
    wrapped = wrapper_of(original)
    for mod in list(sys.modules.values()):
        if getattr(mod, "__name__", "").startswith("bench") and getattr(mod, name, None) is original:
            setattr(mod, name, wrapped)


def breakdown(out_dir: Path) -> None:
    """Print where a serial, warm ``bench reproduce`` spends its time, part by part."""
    sys.path.insert(0, str(ROOT))
    t0 = time.perf_counter()
    for module in ("bench.report.reproduce", "bench.flight.experiment", "bench.studies.ablation", "bench.figures.plots",
                   "bench.figures.compare_plots", "bench.figures.html_view", "bench.report.render", "scipy.linalg"):
        importlib.import_module(module)
    imports_s = time.perf_counter() - t0
    from threadpoolctl import threadpool_limits
    threadpool_limits(limits=1)          # one BLAS thread, as the command's workers run
    exclusive: dict[str, float] = collections.defaultdict(float)
    inclusive: dict[str, list[float]] = collections.defaultdict(list)
    children: list[float] = []            # per open part: time spent in the parts it called

    def part(label):
        def wrapper_of(fn):
            @functools.wraps(fn)
            def run(*args, **kwargs):
                start = time.perf_counter()
                children.append(0.0)
                try:
                    return fn(*args, **kwargs)
                finally:
                    took = time.perf_counter() - start
                    exclusive[label] += took - children.pop()
                    if children:
                        children[-1] += took
            return run
        return wrapper_of

    def job(label):
        def wrapper_of(fn):
            @functools.wraps(fn)
            def run(*args, **kwargs):
                start = time.perf_counter()
                try:
                    return fn(*args, **kwargs)
                finally:
                    inclusive[label].append(time.perf_counter() - start)
            return run
        return wrapper_of

    for label, functions in PARTS.items():
        for module, name in functions:
            _replace_everywhere(module, name, part(label))
    for label, (module, name) in JOBS.items():
        _replace_everywhere(module, name, job(label))
    reproduce = sys.modules["bench.report.reproduce"].reproduce
    t0 = time.perf_counter()
    reproduce(out_dir, workers=1, progress=lambda line: None)
    total = time.perf_counter() - t0
    print(f"\nbreakdown of bench reproduce --workers 1, in one process, warm ({total:.1f} s; "
          f"imports before it {imports_s:.1f} s):")
    for label, seconds in sorted(exclusive.items(), key=lambda kv: -kv[1]):
        print(f"  {label:42s} {seconds:6.2f} s  {100 * seconds / total:5.1f} %")
    rest = total - sum(exclusive.values())
    print(f"  {'everything else':42s} {rest:6.2f} s  {100 * rest / total:5.1f} %")
    print("jobs (inclusive):")
    for label, times in inclusive.items():
        print(f"  {label:42s} {len(times):3d} x {sum(times) / len(times):5.2f} s = {sum(times):6.2f} s")


def against(rev: str, pairs: int, tmp: Path) -> None:
    """Print the walls of ``bench reproduce`` alternated between a worktree of ``rev`` and
    this tree, and the median ratio of the runs taken back to back (this tree / ``rev``)."""
    tree = tmp / "against"
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), rev],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        trees = {rev: tree, "this tree": ROOT}
        walls: dict[str, list[float]] = {name: [] for name in trees}
        for name, where in trees.items():        # warm each tree's numba cache
            _reproduce_in(where, tmp / "warm")
        for i in range(pairs):
            for name in (list(trees) if i % 2 == 0 else list(trees)[::-1]):
                walls[name].append(_reproduce_in(trees[name], tmp / "pair"))
        for name, ws in walls.items():
            print(f"bench reproduce, {name:>12}: " + " ".join(f"{w:5.1f}" for w in ws)
                  + f" s (median {statistics.median(ws):.1f} s)")
        ratios = [b / a for a, b in zip(walls[rev], walls["this tree"])]
        print(f"this tree / {rev}, pair by pair: " + " ".join(f"{r:.2f}" for r in ratios)
              + f" (median {statistics.median(ratios):.2f})")
    finally:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _reproduce_in(tree: Path, out: Path) -> float:
    """Wall time of ``bench reproduce`` run from ``tree``'s own code (its directory first)."""
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "bench.cli", "reproduce", "--out", str(out)], cwd=tree,
                   env={**os.environ, "PYTHONPATH": str(tree)}, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--breakdown-only", action="store_true", help="print only the breakdown")
    parser.add_argument("--against", metavar="REV",
                        help="instead: alternate bench reproduce between a git worktree of REV and "
                             "this tree, and print the median ratio of back-to-back runs")
    parser.add_argument("--pairs", type=int, default=5, help="pairs of runs for --against (default 5)")
    parser.add_argument("--warm", type=int, metavar="N",
                        help="instead: time N warm runs of bench reproduce (median and spread)")
    args = parser.parse_args()
    if args.warm:
        with tempfile.TemporaryDirectory() as tmp:
            out = str(Path(tmp) / "rep")
            timed(["reproduce", "--out", out])                        # make sure the cache is warm
            walls = [timed(["reproduce", "--out", out]) for _ in range(args.warm)]
        print(f"bench reproduce, warm, {os.cpu_count()} cores: " + " ".join(f"{w:5.1f}" for w in walls)
              + f" s (median {statistics.median(walls):.1f} s, min {min(walls):.1f}, max {max(walls):.1f})")
        return
    if args.against:
        with tempfile.TemporaryDirectory() as tmp:
            against(args.against, args.pairs, Path(tmp))
        return
    with tempfile.TemporaryDirectory() as tmp:
        out = str(Path(tmp) / "rep")
        if not args.breakdown_only:
            cold_env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp) / "numba-cold")}
            cold_run_env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp) / "numba-cold-run")}
            run = ["run", "flying_wing_600_augmented", "--no-plots", "--out", str(Path(tmp) / "one")]
            print(f"bench run flying_wing_600_augmented, cold cache: {timed(run, cold_run_env):6.1f} s")
            print(f"bench run flying_wing_600_augmented, warm:       {timed(run):6.1f} s")
            timed(["reproduce", "--out", out])                        # make sure the cache is warm
            print(f"bench reproduce, warm, {os.cpu_count()} cores:             "
                  f"{timed(['reproduce', '--out', out]):6.1f} s")
            print(f"bench reproduce, warm, --workers 1:           "
                  f"{timed(['reproduce', '--out', out, '--workers', '1']):6.1f} s")
            print(f"bench reproduce, empty numba cache:           "
                  f"{timed(['reproduce', '--out', out], cold_env):6.1f} s")
            paper = ["reproduce", "--cases", "simple", "flight", "--out", out]
            print(f"bench reproduce --cases simple flight (the paper's cases), warm: "
                  f"{timed(paper):6.1f} s")
            paper_cold_env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp) / "numba-cold-paper")}
            print(f"bench reproduce --cases simple flight, empty numba cache:        "
                  f"{timed(paper, paper_cold_env):6.1f} s")
        breakdown(Path(tmp) / "breakdown")


if __name__ == "__main__":
    main()
