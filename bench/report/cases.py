"""Running the paper's cases: one case (log, summary, figures), one comparison, one ablation."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Collection, Mapping, Sequence


from bench.analysis.compare import RunLog, check_comparable, metrics_table, units_note, write_table
from bench.errors import ScenarioError
from bench.io.log import load_log
from bench.config.scenario import SCENARIO_DIR, load_scenario
from bench.report.paper import UNAVAILABLE


@dataclass
class CaseResult:
    """How one paper case went.

    ``status`` is ``ran``, ``unavailable`` (no scenario file), ``failed``
    (raised; ``message`` says why) or ``interrupted``.
    """

    case: dict
    status: str
    run: RunLog | None = None
    message: str = ""
    timings_s: dict = field(default_factory=dict)

    @property
    def name(self) -> str:
        return self.case["name"]

    def __getstate__(self) -> dict:
        """A result crosses to another process as the directory its run wrote (see
        :func:`_run_by_path`), not as the log itself."""
        return {**self.__dict__, "run": _run_by_path(self.run)}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state, run=_run_from_path(state["run"]))


def _run_by_path(run: RunLog | None):
    """``run`` as ``(label, directory)``: its ``log.parquet`` and ``summary.json`` are there
    already, and the receiving process reads them back (:func:`_run_from_path`)."""
    return None if run is None else (run.label, run.path)


def _run_from_path(by_path) -> RunLog | None:
    if by_path is None:
        return None
    label, path = by_path
    return RunLog(label, load_log(path, require_summary=True), path)


def _scenario_path(case: Mapping) -> Path:
    return SCENARIO_DIR / f"{case['scenario']}.yaml"


def _validates(case: Mapping, overrides: Sequence[str]) -> bool:
    try:
        load_scenario(_scenario_path(case), overrides)
    except ScenarioError:
        return False
    return True


def run_case(case: Mapping, out_root: Path, overrides: Sequence[str] = (),
             figures: Collection[str] | None = None) -> CaseResult:
    """Run one case into ``out_root/<name>``: log, summary, figures (those named in
    ``figures``, or all of :data:`bench.figures.plots.FIGURES`; all of them, too, when there is no
    interactive view to show the rest) and its view; time each part."""
    from bench.flight.experiment import run_scenario
    from bench.figures.plots import FIGURES, VIEW_FILE, write_run_figures

    if not _scenario_path(case).exists():
        return CaseResult(dict(case), "unavailable",
                          message=f"{UNAVAILABLE} (no scenarios/{case['scenario']}.yaml)")
    out = out_root / case["name"]
    t0 = time.perf_counter()
    try:
        outcome = run_scenario(_scenario_path(case), overrides, out_dir=out, plots=False,
                               publish=False)   # reproduce() publishes the whole directory
    except Exception as exc:  # a case that cannot be flown is a result, not a crash of the others
        return CaseResult(dict(case), "failed", message=f"{type(exc).__name__}: {exc}",
                          timings_s={"total": time.perf_counter() - t0})
    t1 = time.perf_counter()
    written = write_run_figures(outcome.frame, out, only=figures, shared_scripts=_shared_scripts(out_root))
    if figures is not None and not any(p.name == VIEW_FILE for p in written):
        # no interactive view here (Bokeh is not installed): the figures are all there is
        write_run_figures(outcome.frame, out, view=False, only=set(FIGURES) - set(figures))
    t2 = time.perf_counter()
    sim = outcome.result.wall_time_s
    res = CaseResult(dict(case), "interrupted" if outcome.result.interrupted else "ran",
                     RunLog(case["name"], outcome.frame, out),
                     timings_s={"simulation": sim, "setup_metrics_io": (t1 - t0) - sim,
                                "plots": t2 - t1, "total": t2 - t0})
    return res


@dataclass
class ComparisonResult:
    """One baseline/augmented comparison: its table, problems and files."""

    spec: dict
    runs: list[RunLog]
    problems: list[str]
    table: object = None
    out_dir: Path | None = None
    seconds: float = 0.0

    def __getstate__(self) -> dict:
        """The runs cross to another process as their directories (:func:`_run_by_path`)."""
        return {**self.__dict__, "runs": [_run_by_path(r) for r in self.runs]}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state, runs=[_run_from_path(r) for r in state["runs"]])


def _shared_scripts(out_root: Path) -> Path | None:
    """The BokehJS file :func:`bench.report.reproduce.reproduce` wrote once for every page of
    its directory, or None (then each page inlines its own)."""
    try:
        from bench.figures.html_view import shared_scripts_path
        path = shared_scripts_path(out_root)
    except ImportError:          # no bokeh: no view at all
        return None
    return path if path.is_file() else None


def compare_case_runs(spec: Mapping, results: Mapping[str, CaseResult], out_root: Path) -> ComparisonResult | None:
    """Compare the runs of ``spec`` when all of them ran; None otherwise."""
    from bench.figures.compare_plots import write_overlay_figures
    from bench.figures.plots import write_view_beside

    if not all(name in results and results[name].status == "ran" for name in spec["runs"]):
        return None
    t0 = time.perf_counter()
    runs = [results[name].run for name in spec["runs"]]
    out = out_root / f"compare_{spec['name']}"
    problems = check_comparable(runs)
    table = metrics_table(runs)
    write_table(table, out, note=units_note(runs))
    write_overlay_figures(runs, out, spec.get("paper_figures") or {})
    write_view_beside(runs, out, title=spec["name"], shared_scripts=_shared_scripts(out_root))
    return ComparisonResult(dict(spec), runs, problems, table, out, time.perf_counter() - t0)


def case_scenario(case: Mapping, overrides: Sequence[str]):
    """The validated :class:`bench.config.scenario.Scenario` of ``case`` with ``overrides``, or None
    when it has no scenario file or does not validate (its job reports why)."""
    try:
        return load_scenario(_scenario_path(case), overrides)[0]
    except (ScenarioError, OSError):
        return None


@dataclass
class VariantResult:
    """One flown variant of an ablation (:func:`ablate_variant`): its table row, or why it
    could not be flown (``error``), the sign-term width it used, and the seconds taken."""

    case: str
    variant: str
    row: dict | None = None
    error: str = ""
    sign_epsilon: float | None = None
    seconds: float = 0.0


def ablation_variants(flown_as_cases: Collection[str] = ("shipped",)) -> list[str]:
    """The variants of an ablation to fly as jobs: all but those a case of the report flies
    (``flown_as_cases``: ``shipped`` is the case's own run, see :func:`variants_flown_as_cases`)."""
    from bench.studies.ablation import VARIANTS
    return [v.name for v in VARIANTS if v.name not in flown_as_cases]


def variants_flown_as_cases(case: Mapping, scenarios: Mapping[str, object],
                            overrides: Sequence[str]) -> dict[str, str]:
    """Variant -> the name of the case whose run it is, among the cases of ``scenarios``
    (name -> :func:`case_scenario`): ``shipped`` is ``case`` itself, and so is
    ``sign_smoothed`` when the case's K_z is 0 (Eq. 31's switching term is K_z times the
    only factor the smoothing changes: the variant flies the shipped law); ``nn_off`` is
    the case that flies the same scenario without the NN (its baseline, as shipped), when
    there is one (:meth:`bench.config.scenario.Scenario.flies_like`)."""
    from bench.studies.ablation import VARIANTS, variant_overrides
    out = {"shipped": case["name"]}
    own = scenarios.get(case["name"])
    if own is not None and own.nn.k_z == 0:
        out["sign_smoothed"] = case["name"]
    nn_off = next(v for v in VARIANTS if v.name == "nn_off")
    without_nn = case_scenario(case, variant_overrides(nn_off, overrides, None))
    if without_nn is None:
        return out
    for name, scenario in scenarios.items():
        if name != case["name"] and scenario is not None and scenario.flies_like(without_nn):
            out["nn_off"] = name
            break
    return out


def ablate_variant(case: Mapping, overrides: Sequence[str], variant: str) -> VariantResult:
    """Fly one variant of the ablation of an augmented case (a job of its own, so that the
    variants of one case spread over the workers); nothing is written."""
    from bench.studies.ablation import VARIANTS, augmented_scenario, described_row, fly_variant, sign_epsilon
    t0 = time.perf_counter()
    v = next(v for v in VARIANTS if v.name == variant)
    try:
        sc = augmented_scenario(_scenario_path(case), overrides)
        eps = sign_epsilon(sc) if v.name == "sign_smoothed" else None
        frame = fly_variant(_scenario_path(case), overrides, v, eps)
        row = described_row(v, frame, eps, sc.nn.k_z)
    except Exception as exc:  # an ablation that cannot be flown is reported, not fatal
        return VariantResult(case["name"], variant, error=f"{type(exc).__name__}: {exc}",
                             seconds=time.perf_counter() - t0)
    return VariantResult(case["name"], variant, row, sign_epsilon=eps, seconds=time.perf_counter() - t0)


def finish_ablation(case: Mapping, overrides: Sequence[str], as_cases: Mapping[str, CaseResult],
                    variants: Sequence[VariantResult], out_root: Path):
    """The ablation of one augmented case from the case runs that are variants of it
    (``as_cases``: variant -> case result, ``shipped`` at least; see
    :func:`variants_flown_as_cases`) and its flown ``variants``, written to
    ``out_root/ablation_<name>``: returns the :class:`bench.studies.ablation.Ablation`, or the
    reason it failed (str)."""
    from bench.studies.ablation import (VARIANTS, augmented_scenario, conclude_ablation, described_row,
                                sign_epsilon, write_ablation)
    for variant, res in as_cases.items():
        if res.status != "ran":
            which = "the shipped case" if variant == "shipped" else f"case {res.name} (the {variant} variant)"
            return f"{which} did not run: {res.message or res.status}"
    failed = [f"{r.variant}: {r.error}" for r in variants if r.error]
    if failed:
        return "; ".join(failed)
    by = {r.variant: r for r in variants}
    sc = augmented_scenario(_scenario_path(case), overrides)
    eps = next((r.sign_epsilon for r in variants if r.sign_epsilon is not None), None)
    if eps is None:      # sign_smoothed is the shipped run (K_z = 0), not flown: its design says
        eps = sign_epsilon(sc, as_cases["shipped"].run.frame.attrs["summary"]["design"])
    rows = [described_row(v, as_cases[v.name].run.frame, eps, sc.nn.k_z) if v.name in as_cases
            else by[v.name].row for v in VARIANTS]
    abl = conclude_ablation(_scenario_path(case), overrides, sc, eps, rows)
    write_ablation(abl, out_root / f"ablation_{case['name']}")
    return abl
