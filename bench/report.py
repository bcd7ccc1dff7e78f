"""Reproducing the paper: run its cases, compare each pair, judge its claims, write the report.

The cases, figures, claims and the paper's numbers are data
(``data/paper_claims.yaml``); this module holds the verdict logic (one function
per claim ``kind`` in :data:`VERDICTS`) and the report::

    from bench.report import reproduce
    rep = reproduce("reproduce")            # every case; report.md in reproduce/
    [(c.claim["id"], c.verdict) for c in rep.claims]

A case whose scenario file is not in this tree is reported as such; its
figures and claims say "not available in this tree".  Verdicts are computed
from the measured numbers each time, never stored.
"""

from __future__ import annotations

import datetime as _dt
import time
from concurrent.futures import as_completed
from contextlib import nullcontext
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Mapping, Sequence

import numpy as np
import yaml

from bench.compare import (RunLog, check_comparable, format_markdown, max_response_difference,
                           metrics_table, units_note, write_table)
from bench.atomic_files import atomic_write_text
from bench.provenance import git_revision
from bench.metrics import run_metrics
from bench.outdir import publish_dir
from bench.resources import DATA_DIR
from bench.scenario import SCENARIO_DIR, ScenarioError, load_scenario
from bench.workers import default_workers, done_future, worker_pool

PAPER_FILE = DATA_DIR / "paper_claims.yaml"
REPORT_FILE = "report.md"
HTML_FILE = "report.html"

HOLDS, PARTIAL, FAILS = "holds", "partially", "does not hold"
UNAVAILABLE = "not available in this tree"
NOT_RUN = "not run"
NOT_JUDGED = "cannot be judged (case failed)"


# ----------------------------------------------------------------------------- the paper
def load_paper(path: str | Path = PAPER_FILE) -> dict:
    """The cases, comparisons, figures and claims of ``data/paper_claims.yaml``."""
    data = yaml.safe_load(Path(path).read_text())
    for key in ("cases", "comparisons", "figures", "claims"):
        data.setdefault(key, [])
    data.setdefault("sections", {})
    return data


def select_cases(paper: Mapping, selectors: Sequence[str] | None) -> list[dict]:
    """The cases named by ``selectors`` (case names or groups, e.g. ``simple``); all if None.

    Raises
    ------
    ValueError
        For a selector that names no case or group.
    """
    cases = list(paper["cases"])
    if not selectors:
        return cases
    known = {c["name"] for c in cases} | {c.get("group") for c in cases}
    unknown = [s for s in selectors if s not in known]
    if unknown:
        raise ValueError(f"--cases {', '.join(unknown)}: no such case or group "
                         f"(cases: {', '.join(c['name'] for c in cases)}; "
                         f"groups: {', '.join(sorted({c.get('group', '') for c in cases}))})")
    return [c for c in cases if c["name"] in selectors or c.get("group") in selectors]


# ---------------------------------------------------------------------------- running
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


def _scenario_path(case: Mapping) -> Path:
    return SCENARIO_DIR / f"{case['scenario']}.yaml"


def _validates(case: Mapping, overrides: Sequence[str]) -> bool:
    try:
        load_scenario(_scenario_path(case), overrides)
    except ScenarioError:
        return False
    return True


def run_case(case: Mapping, out_root: Path, overrides: Sequence[str] = ()) -> CaseResult:
    """Run one case into ``out_root/<name>``: log, summary, figures; time each part."""
    from bench.experiment import run_scenario
    from bench.plots import write_run_figures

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
    write_run_figures(outcome.frame, out)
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


def compare_case_runs(spec: Mapping, results: Mapping[str, CaseResult], out_root: Path) -> ComparisonResult | None:
    """Compare the runs of ``spec`` when all of them ran; None otherwise."""
    from bench.compare_plots import write_overlay_figures
    from bench.plots import write_view_beside

    if not all(name in results and results[name].status == "ran" for name in spec["runs"]):
        return None
    t0 = time.perf_counter()
    runs = [results[name].run for name in spec["runs"]]
    out = out_root / f"compare_{spec['name']}"
    problems = check_comparable(runs)
    table = metrics_table(runs)
    write_table(table, out, note=units_note(runs))
    write_overlay_figures(runs, out, spec.get("paper_figures") or {})
    write_view_beside(runs, out, title=spec["name"])
    return ComparisonResult(dict(spec), runs, problems, table, out, time.perf_counter() - t0)


# ---------------------------------------------------------------------------- verdicts
@dataclass
class ClaimVerdict:
    """A claim of the paper beside what this run measured."""

    claim: dict
    measured: str
    verdict: str


def criterion(c: Mapping, key: str) -> float:
    """A threshold of ``criteria``: ``{value, reason}`` in the claims file, or a bare number."""
    v = c[key]
    return float(v["value"] if isinstance(v, Mapping) else v)


def criteria_reasons(claim: Mapping) -> list[tuple[str, float, str]]:
    """``(name, value, reason)`` of each threshold of a claim (reason "" if none given)."""
    out = []
    for key, v in (claim.get("criteria") or {}).items():
        if isinstance(v, Mapping):
            out.append((key, float(v["value"]), str(v.get("reason", ""))))
        else:
            out.append((key, float(v), ""))
    return out


def _metrics(run: RunLog) -> dict:
    return run_metrics(run.frame, run.dt_s)


def _departure_text(run: RunLog) -> str:
    return f"departed at t = {run.departure_time_s:.1f} s" if run.departed else "did not depart"


def _verdict_tracks_within(claim: Mapping, runs: Mapping[str, RunLog]) -> tuple[str, str]:
    run = runs[claim["case"]]
    c = claim["criteria"]
    m = _metrics(run)
    pct = m["peak_tracking_error_pct"]
    text = (f"peak tracking error {pct:.3g} % of peak y_m (RMS {m['rms_tracking_error']:.3g}); "
            f"{_departure_text(run)}")
    if run.departed or not np.isfinite(pct):
        return text, FAILS
    if pct <= criterion(c, "limit_pct"):
        return text, HOLDS
    return text, PARTIAL if pct <= criterion(c, "partial_pct") else FAILS


def _tail(run: RunLog, fraction: float) -> RunLog:
    n = len(run.frame)
    start = int(n * (1.0 - fraction))
    frame = run.frame.iloc[start:].reset_index(drop=True)
    frame.attrs = run.frame.attrs
    return RunLog(run.label, frame, run.path)


def _verdict_bounded_no_tracking(claim: Mapping, runs: Mapping[str, RunLog]) -> tuple[str, str]:
    run = runs[claim["case"]]
    c = claim["criteria"]
    m_all = _metrics(run)
    fraction = criterion(c, "tail_fraction")
    tail = _metrics(_tail(run, fraction))
    # the tail's error relative to the whole run's peak y_m (the tail may hold no command peak)
    tail_pct = 100.0 * tail["peak_tracking_error"] / m_all["peak_y_model"]
    text = (f"peak tracking error over the last {100 * fraction:.0f} % of the run "
            f"{tail_pct:.3g} % of peak y_m (whole run {m_all['peak_tracking_error_pct']:.3g} %); "
            f"{'states left the bound: ' + _departure_text(run) if run.departed else 'states stayed bounded'}")
    not_tracking = bool(tail_pct > criterion(c, "no_tracking_pct")) or run.departed
    if not not_tracking:
        return text, FAILS
    return text, PARTIAL if run.departed else HOLDS


def _verdict_nearly_identical(claim: Mapping, runs: Mapping[str, RunLog]) -> tuple[str, str]:
    base, aug = runs[claim["baseline"]], runs[claim["case"]]
    c = claim["criteria"]
    m = _metrics(aug)
    diff_pct = 100.0 * max_response_difference(base, aug) / m["peak_y_model"]
    nn_ratio = m["peak_nn_output"] / m["peak_u_nominal"] if m["peak_u_nominal"] > 0 else float("inf")
    text = (f"peak |y_aug - y_base| {diff_pct:.3g} % of peak y_m; peak NN output "
            f"{m['peak_nn_output']:.3g} = {nn_ratio:.3g} x peak nominal control; "
            f"baseline {_departure_text(base)}, augmented {_departure_text(aug)}")
    same = diff_pct <= criterion(c, "max_difference_pct") and not (base.departed or aug.departed)
    quiet = nn_ratio <= criterion(c, "max_nn_to_nominal")
    return text, HOLDS if same and quiet else PARTIAL if same or quiet else FAILS


def _verdict_fails_or_departs(claim: Mapping, runs: Mapping[str, RunLog]) -> tuple[str, str]:
    run = runs[claim["case"]]
    c = claim["criteria"]
    m = _metrics(run)
    paper_t = (claim.get("paper") or {}).get("departure_time_s")
    text = f"peak tracking error {m['peak_tracking_error_pct']:.3g} % of peak y_m; {_departure_text(run)}"
    if paper_t is not None:
        text += f" (paper: t = {paper_t:g} s)"
    if run.departed:
        return text, HOLDS
    return text, PARTIAL if m["peak_tracking_error_pct"] > criterion(c, "no_tracking_pct") else FAILS


def design_bandwidth_rad_s(run: RunLog) -> float:
    """The fastest mode of the design closed loop, ``max |eig(A_hat)|`` (rad/s), from the
    run's design facts (nan if the run has none)."""
    a_hat = (run.summary.get("design") or {}).get("A_hat")
    if not a_hat:
        return float("nan")
    return float(np.max(np.abs(np.linalg.eigvals(np.asarray(a_hat, dtype=float)))))


def _smoothness(run: RunLog, m: Mapping, c: Mapping) -> tuple[bool, str]:
    """Is the NN's output ``u_ad - nu_r`` smooth (criterion ``max_reversals_per_bandwidth``)?"""
    w = design_bandwidth_rad_s(run)
    allowed = criterion(c, "max_reversals_per_bandwidth") * w / np.pi
    rev = m["chatter_nn_total_per_s"]
    text = (f"NN output u_ad - nu_r reverses {rev:.3g} /s (applied u {m['chatter_u_per_s']:.3g} /s, "
            f"u0 {m['chatter_u_nominal_per_s']:.3g} /s) against {allowed:.3g} /s allowed "
            f"(max |eig A_hat| = {w:.3g} rad/s)")
    return bool(rev <= allowed), text


def _verdict_smooth_control(claim: Mapping, runs: Mapping[str, RunLog]) -> tuple[str, str]:
    run = runs[claim["case"]]
    c = claim["criteria"]
    m = _metrics(run)
    smooth, text = _smoothness(run, m, c)
    ratio = m["peak_u"] / m["peak_u_nominal"] if m["peak_u_nominal"] > 0 else float("inf")
    same_order = bool(ratio <= criterion(c, "max_control_to_nominal"))
    text += (f"; peak augmented control {m['peak_u']:.3g} = {ratio:.3g} x peak nominal "
             f"{m['peak_u_nominal']:.3g} (peak nu_r {m['peak_u_robust']:.3g}); {_departure_text(run)}")
    if run.departed:
        return text, FAILS
    return text, HOLDS if smooth and same_order else PARTIAL if smooth or same_order else FAILS


def _verdict_stable_tracks_reasonable(claim: Mapping, runs: Mapping[str, RunLog]) -> tuple[str, str]:
    aug = runs[claim["case"]]
    base = runs.get(claim.get("baseline", ""))
    c = claim["criteria"]
    m = _metrics(aug)
    pct = m["peak_tracking_error_pct"]
    sat_s = m.get("time_on_position_limit_s", 0.0)
    nn_ratio = m["peak_nn_output"] / m["peak_u_nominal"] if m["peak_u_nominal"] > 0 else float("inf")
    parts = [f"peak tracking error {pct:.3g} % of peak y_m", _departure_text(aug)]
    if "peak_elevon_deg" in m:
        parts.append(f"peak elevon {m['peak_elevon_deg']:.3g} deg, {sat_s:.3g} s on its position limit")
    parts.append(f"peak NN output {m['peak_nn_output']:.3g} = {nn_ratio:.3g} x peak nominal control")
    smooth = True
    if "max_reversals_per_bandwidth" in c:
        smooth, smooth_text = _smoothness(aug, m, c)
        parts.append(smooth_text)
    better = None
    if base is not None:
        rms_base = _metrics(base)["rms_tracking_error"]
        better = m["rms_tracking_error"] < rms_base
        parts.append(f"RMS error {m['rms_tracking_error']:.3g} vs baseline {rms_base:.3g}")
    text = "; ".join(parts)
    if aug.departed:
        return text, FAILS
    checks = [pct <= criterion(c, "limit_pct"), sat_s <= criterion(c, "max_time_on_position_limit_s"),
              nn_ratio <= criterion(c, "max_nn_to_nominal"), smooth]
    if all(checks):
        return text, HOLDS
    tracks_partly = "partial_pct" in c and pct <= criterion(c, "partial_pct")
    return text, PARTIAL if (better or checks[0] or tracks_partly) else FAILS


#: claim kind -> verdict function ``(claim, runs by case name) -> (measured text, verdict)``
VERDICTS: dict[str, Callable[[Mapping, Mapping[str, RunLog]], tuple[str, str]]] = {
    "tracks_within": _verdict_tracks_within,
    "bounded_no_tracking": _verdict_bounded_no_tracking,
    "nearly_identical": _verdict_nearly_identical,
    "fails_or_departs": _verdict_fails_or_departs,
    "stable_tracks_reasonable": _verdict_stable_tracks_reasonable,
    "smooth_control": _verdict_smooth_control,
}


def _claim_cases(claim: Mapping) -> list[str]:
    return [claim[k] for k in ("baseline", "case") if k in claim]


def evaluate_claims(paper: Mapping, results: Mapping[str, CaseResult]) -> list[ClaimVerdict]:
    """A verdict for every claim: computed from its cases' logs, or why it could not be."""
    out = []
    for claim in paper["claims"]:
        missing = [n for n in _claim_cases(claim) if n not in results or results[n].status != "ran"]
        if missing:
            why = {n: (results[n].message or results[n].status) if n in results else "not selected"
                   for n in missing}
            if any(n in results and results[n].status == "unavailable" for n in missing):
                verdict = UNAVAILABLE
            elif any(n in results for n in missing):
                verdict = NOT_JUDGED  # a case failed or was interrupted
            else:
                verdict = NOT_RUN
            out.append(ClaimVerdict(dict(claim), "; ".join(f"{n}: {w}" for n, w in why.items()), verdict))
            continue
        runs = {n: results[n].run for n in _claim_cases(claim)}
        measured, verdict = VERDICTS[claim["kind"]](claim, runs)
        out.append(ClaimVerdict(dict(claim), measured, verdict))
    return out


# ----------------------------------------------------------------------------- report
@dataclass
class Reproduction:
    """What ``reproduce`` produced."""

    out_dir: Path
    results: dict[str, CaseResult]
    comparisons: list[ComparisonResult]
    claims: list[ClaimVerdict]
    report_path: Path
    html_path: Path | None
    timings_s: dict
    ablations: dict = field(default_factory=dict)


def _md_escape(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _criteria_cell(claim: Mapping) -> str:
    return ", ".join(f"{name} = {value:g}" for name, value, _ in criteria_reasons(claim)) or "-"


def _assumptions_of(rep: Reproduction, claim: Mapping) -> list[dict]:
    res = rep.results.get(claim.get("case", ""))
    if res is None or res.run is None:
        return []
    return res.run.summary.get("assumptions") or []


def render_claims(paper: Mapping, rep: Reproduction) -> list[str]:
    """The claims table (verdict last), each threshold's reason and the theorem's assumptions."""
    from bench.assumptions import status_text
    L = ["## Claims\n",
         "Verdicts are computed from this run's logs. Every threshold is listed with its reason "
         "below the table; *assumptions* are those of the paper's stability result for the "
         "claim's case (`summary.json` of the case, from `bench/assumptions.py`): a verdict on a "
         "case that breaks one is outside what the theorem promises.\n",
         "| claim | paper | this run | thresholds | theorem's assumptions (case) | verdict |",
         "|---|---|---|---|---|---|"]
    for c in rep.claims:
        L.append(f"| `{c.claim['id']}` | {_md_escape(c.claim['statement'])} | {_md_escape(c.measured)} "
                 f"| {_md_escape(_criteria_cell(c.claim))} "
                 f"| {_md_escape(status_text(_assumptions_of(rep, c.claim))) or '-'} "
                 f"| **{c.verdict}** |")
    L.append("")
    L.append("Where each threshold comes from:\n")
    for c in rep.claims:
        for name, value, reason in criteria_reasons(c.claim):
            L.append(f"- `{c.claim['id']}` {name} = {value:g}: {reason or 'no reason given'}")
    L.append("")
    L.append("The theorem's assumptions, per case:\n")
    for name, res in rep.results.items():
        for e in (res.run.summary.get("assumptions") or []) if res.run is not None else []:
            L.append(f"- `{name}` {e['assumption']}: **{e['status']}** ({_md_escape(e['detail'])})")
    L.append("")
    if paper.get("notes"):
        L.append("Read the verdicts with these choices in mind:\n")
        L.extend(f"- {note}" for note in paper["notes"])
        L.append("")
    return L


def render_ablations(rep: Reproduction) -> list[str]:
    """One ablation table per augmented case (``bench ablate``), with its conclusion."""
    from bench.ablation import format_markdown
    if not rep.ablations:
        return []
    L = ["## Which part of the augmentation does the work\n",
         "Each augmented case flown again with one element of the NN law removed "
         "(`bench ablate CASE`; errors in % of peak y_m, controls in the controller's units, "
         "reversals = the chatter measure of `bench/metrics.py`).\n"]
    for name, abl in rep.ablations.items():
        if isinstance(abl, str):
            L.append(f"### `{name}`\n\n*Ablation not run: {_md_escape(abl)}.*\n")
            continue
        L.append(f"### `{name}`\n")
        L.append(format_markdown(abl))
        L.append(f"Full precision: [ablation_{name}/ablation.csv](ablation_{name}/ablation.csv).\n")
    return L


def _is_augmented(case: Mapping, overrides: Sequence[str]) -> bool:
    try:
        return load_scenario(_scenario_path(case), overrides)[0].nn.enabled
    except (ScenarioError, OSError):
        return False


def ablate_case(case: Mapping, out_root: Path, overrides: Sequence[str]):
    """The ablation of one augmented case into ``out_root/ablation_<name>``: returns the
    :class:`bench.ablation.Ablation`, or the reason it failed (str), and the seconds taken."""
    from bench.ablation import ablate, write_ablation
    t0 = time.perf_counter()
    try:
        abl = ablate(_scenario_path(case), overrides)
    except Exception as exc:  # an ablation that cannot be flown is reported, not fatal
        return f"{type(exc).__name__}: {exc}", time.perf_counter() - t0
    write_ablation(abl, out_root / f"ablation_{case['name']}")
    return abl, time.perf_counter() - t0


def render_report(paper: Mapping, rep: Reproduction, overrides: Sequence[str]) -> str:
    """The Markdown report (image links relative to the report's directory)."""
    from bench.plots import VIEW_FILE

    L: list[str] = []
    L.append("# Reproduction of \"Neural-Network Augmentation of Existing Linear Controllers\"\n")
    L.append(f"Generated {_dt.datetime.now().isoformat(timespec='seconds')} by `bench reproduce`, "
             f"project revision `{git_revision()}`.\n")
    if overrides:
        L.append("**Modified runs**: every case was run with " + ", ".join(f"`{o}`" for o in overrides)
                 + ". These are not the paper's runs; the verdicts below judge the modified runs.\n")

    L.extend(render_claims(paper, rep))
    L.extend(render_ablations(rep))
    L.append("## Cases\n")
    L.append("| case | scenario | status | departed | wall time [s] |")
    L.append("|---|---|---|---|---|")
    for r in rep.results.values():
        dep = "-"
        if r.run is not None:
            dep = f"yes, t = {r.run.departure_time_s:.2f} s" if r.run.departed else "no"
        status = r.status if not r.message else f"{r.status}: {r.message}"
        wall = f"{r.timings_s['total']:.1f}" if "total" in r.timings_s else "-"
        view = r.run is not None and (rep.out_dir / r.name / VIEW_FILE).exists()
        name = f"[`{r.name}`]({r.name}/{VIEW_FILE})" if view else f"`{r.name}`"
        L.append(f"| {name} | `{r.case['scenario']}` | {_md_escape(status)} | {dep} | {wall} |")
    L.append("")
    L.append(f"A linked case name opens its interactive view ({VIEW_FILE}: pick signals, zoom, hover).\n")

    L.append("## Figures\n")
    comparisons = {c.spec["name"]: c for c in rep.comparisons}
    for fig in paper["figures"]:
        L.append(f"### Fig. {fig['number']}: {fig['caption']}\n")
        source = fig.get("case") or fig.get("comparison")
        ok = (rep.out_dir / fig["file"]).exists() and (
            (fig.get("case") in rep.results and rep.results[fig["case"]].status == "ran")
            or fig.get("comparison") in comparisons)
        if ok:
            L.append(f"![Fig. {fig['number']} equivalent: {fig['caption']}]({fig['file']})\n")
        else:
            names = [fig["case"]] if "case" in fig else next(
                (c["runs"] for c in paper["comparisons"] if c["name"] == fig.get("comparison")), [source])
            why = [rep.results[n].message or rep.results[n].status if n in rep.results else NOT_RUN
                   for n in names]
            L.append(f"*Not produced ({source}): {'; '.join(dict.fromkeys(why))}.*\n")

    L.append("## Comparisons\n")
    paper_comparisons = [c for c in rep.comparisons if c.spec.get("section") not in paper["sections"]]
    if not paper_comparisons:
        L.append("*No pair of runs was available to compare.*\n")
    L.extend(_render_comparisons(paper_comparisons, rep))
    for key, section in paper["sections"].items():
        own = [c for c in rep.comparisons if c.spec.get("section") == key]
        if not own:
            continue
        L.append(f"## {section['heading']}\n")
        L.append(f"{section.get('text', '')}\n")
        L.append(_render_case_summary([r for r in rep.results.values() if r.case.get("group") == key]))
        L.extend(_render_comparisons(own, rep))

    t = rep.timings_s
    L.append("## Where the time went\n")
    L.append("| part | s |")
    L.append("|---|---|")
    for key in ("simulation", "setup_metrics_io", "plots", "comparisons", "ablation", "report", "total"):
        if key in t:
            L.append(f"| {key.replace('_', ', ')} | {t[key]:.2f} |")
    L.append("")
    return "\n".join(L)


def _render_comparisons(comparisons: Sequence[ComparisonResult], rep: Reproduction) -> list[str]:
    from bench.plots import VIEW_FILE
    L: list[str] = []
    for comp in comparisons:
        rel = comp.out_dir.relative_to(rep.out_dir)
        L.append(f"### {comp.spec['name']}: " + " vs ".join(f"`{r.label}`" for r in comp.runs) + "\n")
        if comp.problems:
            L.append("**Warning, not strictly comparable:** " + "; ".join(comp.problems) + "\n")
        L.append(format_markdown(comp.table))
        L.append(f"{units_note(comp.runs)}. Full precision: [{rel}/metrics.csv]({rel}/metrics.csv).\n")
        if (comp.out_dir / VIEW_FILE).exists():
            L.append(f"Interactive view with the difference trace: [{rel}/{VIEW_FILE}]({rel}/{VIEW_FILE}).\n")
        for png in sorted(comp.out_dir.glob("overlay_*.png")):
            L.append(f"![{comp.spec['name']} {png.stem}]({rel}/{png.name})\n")
    return L


def _render_case_summary(results: Sequence[CaseResult]) -> str:
    """One line per case: how it ended and its tracking error against its response model."""
    rows = ["| case | departed | peak tracking error [% of peak y_m] | rms tracking error |",
            "|---|---|---|---|"]
    for r in results:
        if r.run is None:
            rows.append(f"| `{r.name}` | {_md_escape(r.message or r.status)} | - | - |")
            continue
        m = r.run.summary.get("metrics", {})
        dep = f"yes, t = {r.run.departure_time_s:.2f} s" if r.run.departed else "no"
        rows.append(f"| `{r.name}` | {dep} | {m.get('peak_tracking_error_pct', float('nan')):.3g} "
                    f"| {m.get('rms_tracking_error', float('nan')):.3g} |")
    return "\n".join(rows) + "\n"


def _write_html(md_text: str, path: Path) -> Path | None:
    try:
        import markdown
    except ImportError:  # HTML is a convenience; the Markdown report is the product
        return None
    body = markdown.markdown(md_text, extensions=["tables"])
    html = ("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>bench reproduce</title>\n"
            "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}"
            "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:3px 6px;font-size:90%}"
            "img{max-width:100%}</style></head><body>\n" + body + "\n</body></html>\n")
    atomic_write_text(path, html)
    return path


def reproduce(out_dir: str | Path = "reproduce", overrides: Sequence[str] = (),
              cases: Sequence[str] | None = None, progress: Callable[[str], None] = print,
              paper_file: str | Path = PAPER_FILE, workers: int | None = None) -> Reproduction:
    """Run the paper's cases, compare each pair, judge the claims, write ``report.md``.

    Parameters
    ----------
    out_dir : directory for one sub-directory per case, ``compare_<pair>/`` and the report
    overrides : ``KEY=VALUE`` applied to every case (e.g. ``duration_s=5`` for a quick look)
    cases : case names or groups to run (default: all); claims of cases not run say "not run"
    progress : called with one line per step
    workers : local processes to run the cases in (default: the cores available; 1 runs
        everything in this process)

    Raises
    ------
    ValueError
        For an unknown case selector.
    bench.scenario.ScenarioError
        When ``overrides`` make a valid scenario invalid (bad input).  A scenario
        that is invalid as shipped is reported as a failed case instead.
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
    # the previous report as it was (bench.outdir)
    with publish_dir(final) as pub:
        rep = _reproduce_into(pub.path, paper, selected, overrides, progress, t_start,
                              default_workers() if workers is None else max(1, int(workers)))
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


def _reproduce_into(out: Path, paper: Mapping, selected: list, overrides: list,
                    progress: Callable[[str], None], t_start: float, workers: int) -> Reproduction:
    """The body of :func:`reproduce`, writing into ``out`` (the unpublished directory).

    Every case, every ablation and then every comparison is a job; with ``workers`` > 1
    they run in that many local processes (:mod:`bench.workers`), each drawing its own
    figures, in whatever order they finish."""
    n_jobs = len(selected)
    with (worker_pool(workers) if workers > 1 else nullcontext()) as pool:
        submit = pool.submit if pool is not None else done_future
        case_jobs = {submit(run_case, case, out, overrides): case for case in selected}
        ablation_jobs = {submit(ablate_case, case, out, overrides): case for case in selected
                         if case.get("group") not in paper["sections"] and _is_augmented(case, overrides)}
        results: dict[str, CaseResult] = {}
        for i, future in enumerate(as_completed(case_jobs), 1):
            res = future.result()
            results[res.name] = res
            progress(f"[{i}/{n_jobs}] {_case_line(res)}")
            if res.status == "interrupted":
                raise KeyboardInterrupt
        t_cmp = time.perf_counter()
        comparison_jobs = [submit(compare_case_runs, spec, {r: results[r] for r in spec["runs"]}, out)
                           for spec in paper["comparisons"]
                           if all(results.get(r) is not None and results[r].status == "ran"
                                  for r in spec["runs"])]
        ablations: dict = {}
        ablation_s = 0.0
        for future in as_completed(ablation_jobs):
            name = ablation_jobs[future]["name"]
            ablations[name], seconds = future.result()
            ablation_s += seconds
            progress(f"ablated {name} in {seconds:.1f} s: "
                     + (ablations[name].conclusion.split(":")[0] if not isinstance(ablations[name], str)
                        else f"failed: {ablations[name]}"))
        comparisons = []
        for future in comparison_jobs:
            comp = future.result()
            comparisons.append(comp)
            progress(f"compared {comp.spec['name']} in {comp.seconds:.1f} s -> {comp.out_dir.name}/")
    t_rep = time.perf_counter()
    ablations = {c["name"]: ablations[c["name"]] for c in selected if c["name"] in ablations}
    claims = evaluate_claims(paper, results)
    timings = {k: sum(r.timings_s.get(k, 0.0) for r in results.values())
               for k in ("simulation", "setup_metrics_io", "plots")}
    timings["comparisons"] = sum(c.seconds for c in comparisons)
    timings["ablation"] = ablation_s
    timings["waiting_for_workers"] = t_rep - t_cmp
    rep = Reproduction(out, {c["name"]: results[c["name"]] for c in selected}, comparisons, claims,
                       out / REPORT_FILE, None, timings, ablations)
    timings["report"] = 0.0
    timings["total"] = time.perf_counter() - t_start
    text = render_report(paper, rep, overrides)
    atomic_write_text(rep.report_path, text)
    rep.html_path = _write_html(text, out / HTML_FILE)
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
