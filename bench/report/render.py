"""``report.md`` (and ``report.html``): the claims, ablations, cases, figures and comparisons."""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence


from bench.io.atomic_files import atomic_write_text
from bench.analysis.compare import format_markdown, units_note
from bench.figures import OVERLAY_NAMES
from bench.figures.html_view import VIEW_FILE   # not via bench.figures.plots: that would import matplotlib
from bench.io.provenance import git_revision
from bench.report.cases import CaseResult, ComparisonResult
from bench.report.paper import NOT_RUN
from bench.report.laws import render_laws_table
from bench.report.robustness import render_robustness
from bench.report.verdicts import ClaimVerdict, criteria_reasons


REPORT_FILE = "report.md"
HTML_FILE = "report.html"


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
    from bench.analysis.assumptions import status_text
    L = ["## Claims\n",
         "Verdicts are computed from this run's logs. Every threshold is listed with its reason "
         "below the table; *assumptions* are those of the paper's stability result for the "
         "claim's case (`summary.json` of the case, from `bench/analysis/assumptions.py`): a verdict on a "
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
    from bench.studies.ablation import format_markdown
    if not rep.ablations:
        return []
    L = ["## Which part of the augmentation does the work\n",
         "Each augmented case flown again with one element of the NN law removed "
         "(`bench ablate CASE`; errors in % of peak y_m, controls in the controller's units, "
         "reversals = the chatter measure of `bench/analysis/metrics.py`).\n"]
    for name, abl in rep.ablations.items():
        if isinstance(abl, str):
            L.append(f"### `{name}`\n\n*Ablation not run: {_md_escape(abl)}.*\n")
            continue
        L.append(f"### `{name}`\n")
        L.append(format_markdown(abl))
        L.append(f"Full precision: [ablation_{name}/ablation.csv](ablation_{name}/ablation.csv).\n")
    return L


def render_report(paper: Mapping, rep: Reproduction, overrides: Sequence[str]) -> str:
    """The Markdown report (image links relative to the report's directory)."""
    L: list[str] = []
    L.append("# Reproduction of \"Neural-Network Augmentation of Existing Linear Controllers\"\n")
    L.append(f"Generated {_dt.datetime.now().isoformat(timespec='seconds')} by `bench reproduce`, "
             f"project revision `{git_revision()}`.\n")
    if overrides:
        L.append("**Modified runs**: every case was run with " + ", ".join(f"`{o}`" for o in overrides)
                 + ". These are not the paper's runs; the verdicts below judge the modified runs.\n")

    L.extend(render_claims(paper, rep))
    L.extend(render_robustness(shipped_gamma=_shipped_gamma(), judged_600=[
        c["id"] for c in paper["claims"] if c.get("case") == "flying_wing_600_augmented"]))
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
    if any(r.run is not None and (rep.out_dir / r.name / VIEW_FILE).exists() for r in rep.results.values()):
        L.append(f"A linked case name opens its interactive view ({VIEW_FILE}: pick signals, zoom, hover).\n")
    else:
        L.append("No case has an interactive view: it needs the optional bokeh package "
                 "(`pip install -e '.[view]'`); each case directory holds every figure instead.\n")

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

    laws = paper["sections"].get("laws", {})
    if "table" in laws:
        L.extend(render_laws_table({**laws["table"], "heading": laws["heading"], "text": laws["text"]},
                                   {n: r.run.summary for n, r in rep.results.items() if r.run is not None}))

    L.extend(render_sizes(rep.out_dir))
    L.extend(render_timings(rep.timings_s))
    return "\n".join(L)


#: the kinds of file :func:`render_sizes` counts, by name pattern (first match), in order
SIZE_KINDS = (("run logs (log.parquet: every column at every step)", "log.parquet"),
              ("interactive views (view.html: each its data)", "view.html"),
              ("BokehJS, one copy shared by the views (view_scripts/)", "view_scripts/*"),
              ("figures (*.png)", "*.png"))


def render_sizes(out_dir: Path) -> list[str]:
    """What this directory takes on disk, by kind of file, as written so far (the report
    itself and report.html come after and are small)."""
    out_dir = Path(out_dir)
    files = [f for f in out_dir.rglob("*") if f.is_file()]
    if not files:
        return []
    sizes, seen = {}, set()
    for label, pattern in SIZE_KINDS:
        hits = [f for f in files if f not in seen and f.relative_to(out_dir).match(pattern)]
        seen.update(hits)
        sizes[label] = (len(hits), sum(f.stat().st_size for f in hits))
    rest = [f for f in files if f not in seen]
    sizes["everything else (metrics, summaries, ablation tables)"] = (len(rest), sum(f.stat().st_size for f in rest))
    total = sum(b for _, b in sizes.values())
    L = ["## What this directory holds\n",
         f"{total / 1e6:.1f} MB in {len(files)} files (before this report); the largest part: "
         f"{max(sizes, key=lambda k: sizes[k][1]).split(' (')[0]}. The run logs are kept whole so "
         "that every number above can be recomputed from them (`bench compare`, `load_log`); a "
         "case's figures and view stay readable without its `log.parquet`.\n",
         "| files | count | MB |", "|---|---|---|"]
    L += [f"| {label} | {n} | {b / 1e6:.1f} |" for label, (n, b) in sizes.items() if n]
    L.append("")
    return L


#: the parts of :func:`render_timings`' worker table: each the jobs' own wall times, added up
WORK_PARTS = ("simulation", "setup_metrics_io", "plots", "comparisons", "ablation")


def render_timings(t: Mapping[str, float]) -> list[str]:
    """The "where the time went" section: the command's wall time, and apart from it the work.

    The work parts are summed over the jobs, which run side by side on the workers: with
    N workers their sum can reach N times the command's wall time, so they are a table of
    their own with their own total, never added to the wall time.
    """
    workers = int(t.get("workers", 1) or 1)
    L = ["## Where the time went\n",
         f"Wall time of the command (on {workers} worker process{'es' if workers > 1 else ''}):\n",
         "| wall time | s |", "|---|---|"]
    for key, label in (("waiting_for_workers", "waiting for the workers' last comparisons and ablations"),
                       ("total", "total, up to writing this report")):
        if key in t:
            L.append(f"| {label} | {t[key]:.2f} |")
    L.append("")
    parts = [k for k in WORK_PARTS if k in t]
    if parts:
        L += ["Work done in the jobs, summed over the workers (worker-seconds: each job's own wall "
              "time, added up; with several workers the sum can exceed the wall time):\n",
              "| work | worker-s |", "|---|---|"]
        L += [f"| {k.replace('_', ', ')} | {t[k]:.2f} |" for k in parts]
        L.append(f"| sum | {sum(t[k] for k in parts):.2f} |")
        L.append("")
    return L


def _shipped_gamma() -> dict:
    """Speed in ft/s (str) -> NN learning rate of the shipped ``flying_wing_<speed>_augmented``."""
    from bench.config.scenario import SCENARIO_DIR, ScenarioError, load_scenario
    out = {}
    for path in sorted(SCENARIO_DIR.glob("flying_wing_*_augmented.yaml")):
        speed = path.stem.split("_")[2]
        try:
            out[speed] = float(load_scenario(path)[0].nn.gamma1)
        except (ScenarioError, ValueError, AttributeError):
            continue
    return out


def _render_comparisons(comparisons: Sequence[ComparisonResult], rep: Reproduction) -> list[str]:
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
        for name in OVERLAY_NAMES:              # in reading order: response first
            png = comp.out_dir / f"overlay_{name}.png"
            if png.exists():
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


def write_html(md_text: str, path: Path, title: str = "bench reproduce") -> Path | None:
    """``md_text`` as one HTML page (tables, figures beside it), or None without the
    ``html`` extra (markdown)."""
    try:
        import markdown
    except ImportError:  # HTML is a convenience; the Markdown report is the product
        return None
    body = markdown.markdown(md_text, extensions=["tables"])
    html = ("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" + title + "</title>\n"
            "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}"
            "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:3px 6px;font-size:90%}"
            "img{max-width:100%}</style></head><body>\n" + body + "\n</body></html>\n")
    atomic_write_text(path, html)
    return path
