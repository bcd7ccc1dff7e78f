"""Ablation of the NN augmentation: which part of the adaptive law does the tracking.

An augmented scenario is flown as shipped and with one element of the law taken
away at a time (each a scenario override, run by :func:`bench.flight.experiment.run_scenario`,
so every variant is as deterministic as the shipped run)::

    from bench.studies.ablation import ablate
    abl = ablate("simple_augmented")
    abl.conclusion          # "the robustifying term of Eq. (31) carries the tracking: ..."
    abl.rows[0]["peak_error_pct"]

Variants (:data:`VARIANTS`): ``shipped``; ``learning_off`` (weights frozen at their
initial values); ``robust_off`` (``nu_r = 0``); ``sign_smoothed`` (``zeta/||zeta||``
of Eq. 31 replaced by ``zeta/sqrt(||zeta||^2 + eps^2)``, eps below); ``e_mod_off``
(``lambda1 = lambda2 = 0``); ``nn_off`` (the baseline).

The smoothing width is computed, not typed: ``eps = ||P B_Delta||_2 * e_layer`` with
``e_layer`` = :data:`SIGN_LAYER_FRACTION` of the command amplitude, i.e. the sign
term is smoothed only where the error is smaller than 1 % of the command, below the
paper's 2.5 % error figure; outside that layer it is the exact switching law.

Which element carries the tracking (:func:`conclude`), the rule:
a removal is *material* when the variant departs or raises the peak tracking error
(percent of peak ``y_m``) by at least the paper's whole error bound of Fig. 9
(2.5 points, ``simple_nn_tracks`` in ``data/paper_claims.yaml``): a change smaller
than that is one the paper's own figure of merit does not resolve.  The element is
the material removal that costs most (a departure costs more than any finite
error, an earlier departure more than a later one).  With none material, the NN
as a whole carries it if ``nn_off`` is material; otherwise the NN does not.
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import pandas as pd

from bench.errors import ScenarioError
from bench.analysis.metrics import run_metrics
from bench.resources import PAPER_FILE
from bench.config.scenario import load_scenario, resolve_path
from bench.config.yaml_text import parse_yaml
from bench.studies.delay_margin import judged
from bench.studies.notices import Warn, warn_idle_commands, warn_on_stderr

#: The sign term's boundary layer, as a fraction of the command amplitude (see module doc).
SIGN_LAYER_FRACTION = 0.01

#: The claim whose paper figure sets the materiality threshold.
MATERIALITY_CLAIM = "simple_nn_tracks"


@dataclass(frozen=True)
class Variant:
    """One row of the ablation: a name, what it removes, the overrides that do it."""

    name: str
    element: str              # the element removed, as the conclusion names it
    description: str
    overrides: Mapping[str, Any]


#: The variants, in table order (``sign_smoothed`` gets its ``nn.zeta_epsilon`` at run time).
VARIANTS: tuple[Variant, ...] = (
    Variant("shipped", "", "the scenario as shipped", {}),
    Variant("learning_off", "learning (Eq. 34)", "weights frozen at their initial values",
            {"nn.learning": False}),
    Variant("robust_off", "the robustifying term of Eq. (31)", "nu_r = 0",
            {"nn.robust": False}),
    Variant("sign_smoothed", "the switching part of Eq. (31)",
            "zeta/||zeta|| smoothed to zeta/sqrt(||zeta||^2 + eps^2)", {}),
    Variant("e_mod_off", "e-modification", "lambda1 = lambda2 = 0",
            {"nn.lambda1": 0.0, "nn.lambda2": 0.0}),
    Variant("nn_off", "the NN", "no NN: the baseline", {"nn.enabled": False}),
)
REMOVALS = ("learning_off", "robust_off", "sign_smoothed", "e_mod_off")

#: Table columns: key -> header (units in the header; errors in % of peak y_m).
COLUMNS = {
    "variant": "variant",
    "departed": "departed",
    "peak_error_pct": "peak err [% y_m]",
    "rms_error": "rms err",
    "peak_u": "peak u",
    "peak_u_rate_per_s": "peak du/dt [1/s]",
    "chatter_u_per_s": "u reversals [1/s]",
    "peak_u_adaptive": "peak u_ad",
    "peak_u_robust": "peak nu_r",
    "peak_u_nominal": "peak u0",
    "nn_to_nominal": "peak u_c / peak u0",
}


@dataclass
class Ablation:
    """The ablation of one scenario."""

    scenario: str
    overrides: list[str]
    sign_epsilon: float
    materiality_pct: float
    rows: list[dict]
    carrier: str | None
    conclusion: str
    frames: dict = field(default_factory=dict, repr=False)

    def row(self, variant: str) -> dict:
        return next(r for r in self.rows if r["variant"] == variant)

    def as_dict(self) -> dict:
        return {"scenario": self.scenario, "overrides": self.overrides,
                "sign_epsilon": self.sign_epsilon, "materiality_pct": self.materiality_pct,
                "carrier": self.carrier, "conclusion": self.conclusion,
                "rows": [_json_clean(r) for r in self.rows]}

    def table(self) -> pd.DataFrame:
        return pd.DataFrame(self.rows)


def _json_clean(row: Mapping) -> dict:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in row.items()}


def materiality_pct(paper_file=None) -> float:
    """The paper's peak-error bound of Fig. 9 (percent of peak y_m), from the claims file.

    The file is read here, not through :mod:`bench.report` (which flies ablations: the
    report depends on the analysis, never the other way round).
    """
    claims = parse_yaml(Path(paper_file or PAPER_FILE).read_text())["claims"]
    claim = next(c for c in claims if c["id"] == MATERIALITY_CLAIM)
    return float(claim["paper"]["peak_tracking_error_pct"])


def _override_list(overrides: Sequence[str] | Mapping[str, Any]) -> list[str]:
    if isinstance(overrides, Mapping):
        return [f"{k}={v}" for k, v in overrides.items()]
    return list(overrides)


def sign_epsilon(scenario, design: Mapping | None = None) -> float:
    """``eps = ||P B_Delta||_2 * SIGN_LAYER_FRACTION * command amplitude`` for a scenario (the
    largest amplitude when it has one command per output).

    ``design`` is the design summary of a run of this scenario (``summary["design"]``: its
    ``pb_norm_2`` is ``||P B_Delta||_2``); without it the scenario is designed here."""
    if design is None:
        from bench.flight.build import assemble
        design = assemble(scenario).controller.info()
    amplitude = max(abs(float(c.amplitude)) for c in scenario.commands)   # the largest command
    return float(design["pb_norm_2"] * SIGN_LAYER_FRACTION * amplitude)


def variant_row(variant: Variant, frame: pd.DataFrame) -> dict:
    """The table row of one flown variant, from its log (``attrs`` as run_scenario sets them)."""
    run = frame.attrs["summary"]["run"]
    dt_s = frame.attrs["metadata"]["dt_s"]
    m = run_metrics(frame, dt_s)
    u0 = m["peak_u_nominal"]
    return {
        "variant": variant.name,
        "description": variant.description,
        "departed": bool(run["departed"]),
        "departure_time_s": run["departure_time_s"],
        "peak_error_pct": m["peak_tracking_error_pct"],
        "rms_error": m["rms_tracking_error"],
        "peak_u": m["peak_u"],
        "peak_u_rate_per_s": m["peak_u_rate_per_s"],
        "chatter_u_per_s": m["chatter_u_per_s"],
        "peak_u_adaptive": m["peak_u_adaptive"],
        "peak_u_robust": m["peak_u_robust"],
        "peak_u_nominal": u0,
        "nn_to_nominal": m["peak_nn_total"] / u0 if u0 > 0 else float("nan"),
    }


def _cost(row: Mapping, shipped: Mapping, duration_s: float) -> float:
    """How much a removal costs: the rise of peak error, points; departures rank above all."""
    if row["departed"]:
        return 1e6 + (duration_s - (row["departure_time_s"] or 0.0))
    return row["peak_error_pct"] - shipped["peak_error_pct"]


def _describe(row: Mapping, shipped: Mapping) -> str:
    if row["departed"]:
        return f"departs at t = {row['departure_time_s']:.1f} s"
    return (f"peak error {shipped['peak_error_pct']:.3g} % -> {row['peak_error_pct']:.3g} % "
            f"({row['peak_error_pct'] - shipped['peak_error_pct']:+.3g} points)")


def conclude(rows: Sequence[Mapping], threshold_pct: float, duration_s: float) -> tuple[str | None, str]:
    """Which element carries the tracking (the rule of the module docstring).

    Returns ``(variant name of the carrier or "nn_off" or None, one-line conclusion)``; a
    variant that stayed in the envelope with a peak error that is no number (NaN: ``y_m``
    never moves) leaves it unjudged (None, "cannot be judged: ...").
    """
    by = {r["variant"]: r for r in rows}
    shipped = by["shipped"]
    elements = {v.name: v.element for v in VARIANTS}
    rule = f"material: departs or +{threshold_pct:g} points of peak error, the paper's Fig. 9 bound"
    if shipped["departed"]:
        return None, (f"the shipped law departs at t = {shipped['departure_time_s']:.1f} s: "
                      f"no element carries the tracking")
    unjudged = [r["variant"] for r in rows if not judged(r["departed"], r["peak_error_pct"])]
    if unjudged:
        return None, (f"cannot be judged: the peak error in % of peak y_m of {', '.join(unjudged)} is no "
                      f"number (y_m never moves in this run) [{rule}]")
    removals = [by[n] for n in REMOVALS if n in by]
    material = [r for r in removals
                if r["departed"] or _cost(r, shipped, duration_s) >= threshold_pct]
    if material:
        top = max(material, key=lambda r: _cost(r, shipped, duration_s))
        text = f"{elements[top['variant']]} carries the tracking: without it {_describe(top, shipped)}"
        smooth = by.get("sign_smoothed")
        if top["variant"] == "robust_off" and smooth in material:
            text += f"; through its switching part (smoothed: {_describe(smooth, shipped)})"
        others = [r for r in material if r is not top and not (
            top["variant"] == "robust_off" and r["variant"] == "sign_smoothed")]
        if others:
            text += "; also material: " + ", ".join(
                f"{elements[r['variant']]} ({_describe(r, shipped)})" for r in others)
        immaterial = [r for r in removals if r not in material]
        if immaterial:
            text += "; not material: " + ", ".join(
                f"{elements[r['variant']]} ({_describe(r, shipped)})" for r in immaterial)
        return top["variant"], text + f" [{rule}]"
    base = by.get("nn_off")
    if base is not None and (base["departed"] or _cost(base, shipped, duration_s) >= threshold_pct):
        return "nn_off", (f"no single element: each removal stays within {threshold_pct:g} points of "
                          f"the shipped law, but without the NN {_describe(base, shipped)} [{rule}]")
    if base is None:
        return None, f"no single element is material and the NN was not removed [{rule}]"
    return None, (f"the NN does not carry the tracking: without it {_describe(base, shipped)}, "
                  f"within {threshold_pct:g} points [{rule}]")


def augmented_scenario(path: Path, overrides: Sequence[str]):
    """The validated scenario at ``path`` with ``overrides``, refused unless it has an NN.

    Raises
    ------
    bench.errors.ScenarioError
        For a scenario that does not validate, or one without an NN.
    """
    sc, _ = load_scenario(path, overrides)
    if not sc.nn.enabled:
        law = sc.adaptive
        flies = ("the baseline (no adaptive law)" if law is None
                 else f"the {law.section} law ({law.section}.enabled: true)")
        raise ScenarioError(f"{path}: key 'nn.enabled': ablation takes apart the paper's NN law "
                            f"(nn.enabled: true); this one flies {flies}")
    return sc


def variant_overrides(variant: Variant, base_overrides: Sequence[str], eps: float | None) -> list[str]:
    """The overrides that fly ``variant``: ``base_overrides``, then the variant's own
    (``sign_smoothed`` also sets ``nn.zeta_epsilon = eps``)."""
    extra = dict(variant.overrides)
    if variant.name == "sign_smoothed":
        extra["nn.zeta_epsilon"] = eps
    return list(base_overrides) + [f"{k}={val}" for k, val in extra.items()]


def fly_variant(path: Path, base_overrides: Sequence[str], variant: Variant, eps: float | None,
                out_dir: Path | None = None) -> pd.DataFrame:
    """Fly one variant (:func:`bench.flight.experiment.fly_whole`: a flight stopped by Ctrl-C
    raises ``KeyboardInterrupt``); its log, written straight into ``out_dir`` (log and
    summary, no figures) when given: the caller publishes the ablation's directory whole."""
    from bench.flight.experiment import fly_whole
    return fly_whole(path, variant_overrides(variant, base_overrides, eps), out_dir=out_dir,
                     plots=False, publish=False).frame


def described_row(variant: Variant, frame: pd.DataFrame, eps: float, k_z: float) -> dict:
    """:func:`variant_row`, the ``sign_smoothed`` row's description naming its ``eps``."""
    row = variant_row(variant, frame)
    if variant.name == "sign_smoothed":
        row["description"] = f"{variant.description}, eps = {eps:.3g}" + (
            " (K_z = 0: no switching term, same law as shipped)" if k_z == 0 else "")
    return row


def conclude_ablation(path: Path, base_overrides: Sequence[str], scenario, eps: float,
                      rows: list[dict], frames: dict | None = None, paper_file=None) -> Ablation:
    """The :class:`Ablation` of flown ``rows`` (one per :data:`VARIANTS`, in table order)."""
    threshold = materiality_pct(paper_file)
    carrier, text = conclude(rows, threshold, scenario.duration_s)
    return Ablation(path.stem, list(base_overrides), eps, threshold, rows, carrier, text, frames or {})


def ablate(scenario: str | Path, overrides: Sequence[str] | Mapping[str, Any] = (),
           shipped_frame: pd.DataFrame | None = None, out_dir: str | Path | None = None,
           keep_frames: bool = False, paper_file=None, warn: Warn = warn_on_stderr) -> Ablation:
    """Fly every variant of an augmented scenario and conclude which element tracks.

    Parameters
    ----------
    scenario : a scenario file or shipped name; it must have ``nn.enabled: true``
    overrides : ``KEY=VALUE`` applied to every variant (before the variant's own)
    shipped_frame : the log of the shipped variant when it was already flown with the
        same overrides; flown otherwise
    out_dir : if given, each variant's log and summary go to ``out_dir/<variant>/``
        (no figures) and the table to ``ablation.{json,csv,md}`` there, published whole
        (:func:`bench.io.outdir.publish_dir`: an interrupted ablation leaves the previous one)
    keep_frames : keep each variant's log in ``Ablation.frames``
    warn : told, before anything flies, of each command that never moves in the run
        (:func:`bench.studies.notices.warn_idle_commands`; then nothing can be judged)

    Raises
    ------
    bench.errors.ScenarioError
        For a scenario that does not validate, or one without an NN.
    bench.errors.OutputDirError
        For an ``out_dir`` that cannot be written, holds another kind of output, or that
        another process is writing.
    """
    from bench.io.outdir import publish_dir
    path = resolve_path(scenario)
    base_overrides = _override_list(overrides)
    sc = augmented_scenario(path, base_overrides)
    warn_idle_commands(sc, warn)
    eps = sign_epsilon(sc)
    with contextlib.ExitStack() as stack:
        out = None
        if out_dir is not None:       # published whole: the previous ablation, or this one
            out = stack.enter_context(publish_dir(out_dir, kind="ablation")).path
        rows, frames = [], {}
        for v in VARIANTS:
            if v.name == "shipped" and shipped_frame is not None:
                frame = shipped_frame
            else:
                frame = fly_variant(path, base_overrides, v, eps, None if out is None else out / v.name)
            rows.append(described_row(v, frame, eps, sc.nn.k_z))
            if keep_frames:
                frames[v.name] = frame
        abl = conclude_ablation(path, base_overrides, sc, eps, rows, frames, paper_file)
        if out is not None:
            write_ablation(abl, out)
    return abl


# ----------------------------------------------------------------------------- output
def _fmt(key: str, value) -> str:
    if key == "variant":
        return f"`{value}`"
    if key == "departed":
        return "yes" if value else "no"
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:.3g}"


def format_markdown(abl: Ablation) -> str:
    """The ablation table (Markdown), its variants' descriptions and the conclusion."""
    L = ["| " + " | ".join(COLUMNS.values()) + " |", "|" + "---|" * len(COLUMNS)]
    for r in abl.rows:
        cells = [_fmt(k, r[k]) for k in COLUMNS]
        if r["departed"]:
            cells[1] = f"t = {r['departure_time_s']:.1f} s"
        L.append("| " + " | ".join(cells) + " |")
    L.append("")
    L.append("Variants: " + "; ".join(f"`{r['variant']}` {r['description']}" for r in abl.rows) + ". "
             "u_c = u_ad - nu_r is what the adaptive element subtracts from u0 (Eq. 19); "
             "reversals: direction reversals of u per second (chatter, bench/analysis/metrics.py).")
    L.append("")
    L.append(f"**Which element carries the tracking:** {abl.conclusion}.")
    return "\n".join(L) + "\n"


def write_ablation(abl: Ablation, out_dir: str | Path) -> Path:
    """``ablation.json``, ``ablation.csv`` and ``ablation.md`` in ``out_dir``."""
    from bench.io.atomic_files import atomic_write_text, strict_json
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "ablation.json", strict_json(abl.as_dict(), indent=2) + "\n")
    atomic_write_text(out / "ablation.csv", abl.table().to_csv(index=False))
    atomic_write_text(out / "ablation.md", f"# Ablation of `{abl.scenario}`\n\n" + format_markdown(abl))
    return out
