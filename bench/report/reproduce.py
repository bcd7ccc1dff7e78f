"""``bench reproduce``: every case, ablation and comparison (on local workers), the verdicts
and the report, published whole into one directory."""

from __future__ import annotations

import time
from concurrent.futures import Future, as_completed
from contextlib import nullcontext
from pathlib import Path
from typing import Callable, Mapping, Sequence


from bench.errors import WorkerLostError
from bench.io.atomic_files import atomic_write_text
from bench.io.outdir import publish_dir
from bench.config.scenario import load_scenario
from bench.parallel.workers import REPORT_JOB_IMPORTS, default_workers, done_future, worker_pool
from bench.report.cases import (CaseResult, ablate_variant, ablation_variants, case_scenario,
                                compare_case_runs, finish_ablation, run_case, variants_flown_as_cases,
                                _scenario_path, _validates)
from bench.report.paper import PAPER_FILE, load_paper, select_cases
from bench.report.render import HTML_FILE, REPORT_FILE, Reproduction, write_html, render_report
from bench.report.verdicts import evaluate_claims


def reproduce(out_dir: str | Path = "reproduce", overrides: Sequence[str] = (),
              cases: Sequence[str] | None = None, progress: Callable[[str], None] = print,
              paper_file: str | Path = PAPER_FILE, workers: int | None = None,
              all_figures: bool = False) -> Reproduction:
    """Run the paper's cases, compare each pair, judge the claims, write ``report.md``.

    Parameters
    ----------
    out_dir : directory for one sub-directory per case, ``compare_<pair>/`` and the report
    overrides : ``KEY=VALUE`` applied to every case (e.g. ``duration_s=5`` for a quick look)
    cases : case names or groups to run (default: all); claims of cases not run say "not run"
    progress : called with one line per step
    workers : local processes to run the cases in (default: the cores available; 1 runs
        everything in this process)
    all_figures : draw every figure of every case (:data:`bench.figures.plots.FIGURES`), not only
        those the report shows; each case's interactive view is written either way

    Raises
    ------
    ValueError
        For an unknown case selector.
    bench.config.scenario.ScenarioError
        When ``overrides`` make a valid scenario invalid (bad input).  A scenario
        that is invalid as shipped is reported as a failed case instead.
    bench.errors.WorkerLostError
        When a worker process dies (nothing is written: ``out_dir`` is as it was).
    """
    t_start = time.perf_counter()
    paper = load_paper(paper_file)
    selected = select_cases(paper, cases)
    overrides = list(overrides)
    if overrides:  # bad overrides are bad input: check them before flying anything
        for case in selected:
            if _scenario_path(case).exists() and _validates(case, ()):
                load_scenario(_scenario_path(case), overrides)
    final = Path(out_dir)
    # built in a temporary sibling and swapped in whole: Ctrl-C, SIGTERM or a crash leave
    # the previous report as it was (bench.io.outdir)
    try:
        with publish_dir(final, kind="reproduce") as pub:
            rep = _reproduce_into(pub.path, paper, selected, overrides, progress, t_start,
                                  default_workers() if workers is None else max(1, int(workers)),
                                  all_figures)
    except WorkerLostError as exc:
        raise WorkerLostError(f"{exc}; nothing was written, {final} is as it was. Run again, or with "
                              f"--workers 1 to fly everything in this process") from None
    return _relocated(rep, pub.path, final)


def _moved(path: Path | None, tmp: Path, final: Path) -> Path | None:
    if path is None:
        return None
    try:
        return final / Path(path).relative_to(tmp)
    except ValueError:
        return path


def _relocated(rep: Reproduction, tmp: Path, final: Path) -> Reproduction:
    """The paths of ``rep`` once its directory ``tmp`` has been published as ``final``."""
    rep.out_dir, rep.report_path = final, _moved(rep.report_path, tmp, final)
    rep.html_path = _moved(rep.html_path, tmp, final)
    for comp in rep.comparisons:
        comp.out_dir = _moved(comp.out_dir, tmp, final)
    for res in rep.results.values():
        if res.run is not None:
            res.run.path = _moved(res.run.path, tmp, final)
    return rep


def report_figures(paper: Mapping, case_name: str) -> set[str]:
    """The figures of case ``case_name`` that the report shows (names of
    :data:`bench.figures.plots.FIGURES`, from the paper's figure list)."""
    return {Path(fig["file"]).stem for fig in paper["figures"] if fig.get("case") == case_name}


def interleaved_by_plant(cases: Sequence[Mapping], scenarios: Mapping[str, object]) -> list:
    """``cases`` in the order their jobs are submitted: round-robin over their plant types
    (``scenarios``: name -> :func:`bench.report.cases.case_scenario`), in paper order within
    each.  The plant mostly decides which compiled loop a run flies, so on an empty numba
    cache the workers' first runs compile different loops (each then loads the other's
    from the cache) rather than both compiling the same one."""
    groups: dict = {}
    for case in cases:
        scenario = scenarios.get(case["name"])
        groups.setdefault(None if scenario is None else scenario.plant.type, []).append(case)
    queues = list(groups.values())
    return [queue[i] for i in range(max(map(len, queues), default=0)) for queue in queues if i < len(queue)]


def _reproduce_into(out: Path, paper: Mapping, selected: list, overrides: list,
                    progress: Callable[[str], None], t_start: float, workers: int,
                    all_figures: bool = False) -> Reproduction:
    """The body of :func:`reproduce`, writing into ``out`` (the unpublished directory).

    Every case, every variant of every ablation and every comparison is a job; with
    ``workers`` > 1 they run in that many local processes (:mod:`bench.parallel.workers`), each
    drawing its own figures.  A comparison is submitted as soon as its runs are in; an
    ablation takes its ``shipped`` row from its case's own run (and its ``sign_smoothed``
    row when K_z = 0), its ``nn_off`` row from its baseline case's when that flies the same
    scenario (:func:`bench.report.cases.variants_flown_as_cases`), and is concluded here.
    On workers, the jobs run in the order they are submitted: the cases, the ablations'
    variants, then each comparison once its runs are in."""
    n_jobs = len(selected)
    try:   # the pages of every case and comparison load this one copy of BokehJS
        from bench.figures.html_view import ViewUnavailable, write_shared_scripts
        write_shared_scripts(out)
    except (ImportError, ViewUnavailable):
        pass                     # no bokeh: no interactive views (each case draws every figure)
    scenarios = {case["name"]: case_scenario(case, overrides) for case in selected}
    ablated = [case for case in selected if case.get("group") not in paper["sections"]
               and scenarios[case["name"]] is not None and scenarios[case["name"]].nn.enabled]
    own_pool = worker_pool(workers, REPORT_JOB_IMPORTS) if workers > 1 else nullcontext()
    with own_pool as pool:
        submit = done_future if pool is None else pool.submit
        case_jobs = {submit(run_case, case, out, overrides,
                            None if all_figures else report_figures(paper, case["name"])): case
                     for case in interleaved_by_plant(selected, scenarios)}
        as_cases = {case["name"]: variants_flown_as_cases(case, scenarios, overrides) for case in ablated}
        variant_jobs = {case["name"]: [submit(ablate_variant, case, overrides, v)
                                       for v in ablation_variants(as_cases[case["name"]])]
                        for case in ablated}
        results: dict[str, CaseResult] = {}
        waiting = list(paper["comparisons"])
        comparison_jobs: dict[str, Future] = {}
        for i, future in enumerate(as_completed(case_jobs), 1):
            res = future.result()
            results[res.name] = res
            progress(f"[{i}/{n_jobs}] {_case_line(res)}")
            if res.status == "interrupted":
                raise KeyboardInterrupt
            for spec in [s for s in waiting if all(r in results for r in s["runs"])]:
                waiting.remove(spec)
                if all(results[r].status == "ran" for r in spec["runs"]):
                    comparison_jobs[spec["name"]] = submit(compare_case_runs, spec,
                                                           {r: results[r] for r in spec["runs"]}, out)
        claims = evaluate_claims(paper, results)         # while the workers compare and ablate
        t_cmp = time.perf_counter()
        ablations: dict = {}
        ablation_s = 0.0
        for case in ablated:
            name = case["name"]
            flown = [future.result() for future in variant_jobs[name]]
            seconds = sum(v.seconds for v in flown)
            ablation_s += seconds
            ablations[name] = finish_ablation(case, overrides,
                                              {v: results[c] for v, c in as_cases[name].items()}, flown, out)
            progress(f"ablated {name} in {seconds:.1f} s: "
                     + (ablations[name].conclusion.split(":")[0] if not isinstance(ablations[name], str)
                        else f"failed: {ablations[name]}"))
        comparisons = []
        for spec in paper["comparisons"]:
            if spec["name"] not in comparison_jobs:
                continue
            comp = comparison_jobs[spec["name"]].result()
            comparisons.append(comp)
            progress(f"compared {comp.spec['name']} in {comp.seconds:.1f} s -> {comp.out_dir.name}/")
    t_rep = time.perf_counter()
    ablations = {c["name"]: ablations[c["name"]] for c in selected if c["name"] in ablations}
    timings = {k: sum(r.timings_s.get(k, 0.0) for r in results.values())
               for k in ("simulation", "setup_metrics_io", "plots")}
    timings["comparisons"] = sum(c.seconds for c in comparisons)
    timings["ablation"] = ablation_s
    timings["waiting_for_workers"] = t_rep - t_cmp
    timings["workers"] = workers
    rep = Reproduction(out, {c["name"]: results[c["name"]] for c in selected}, comparisons, claims,
                       out / REPORT_FILE, None, timings, ablations)
    timings["report"] = 0.0
    timings["total"] = time.perf_counter() - t_start
    text = render_report(paper, rep, overrides)
    atomic_write_text(rep.report_path, text)
    rep.html_path = write_html(text, out / HTML_FILE)
    timings["report"] = time.perf_counter() - t_rep
    timings["total"] = time.perf_counter() - t_start
    return rep


def _case_line(res: CaseResult) -> str:
    if res.status not in ("ran", "interrupted"):
        return f"{res.name}: {res.message}"
    t = res.timings_s
    line = (f"{res.name} {res.status} in {t['total']:.1f} s (simulation {t['simulation']:.1f} s, "
            f"plots {t['plots']:.1f} s)")
    if res.run.departed:
        line += (f"; DEPARTED at t = {res.run.departure_time_s:.1f} s, "
                 f"{res.run.summary['run']['departure_reason']}")
    return line
