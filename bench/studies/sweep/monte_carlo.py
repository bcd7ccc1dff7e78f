"""Monte Carlo statistics of a sweep table: departure probability with its interval,
error percentiles, and the figure (error CDFs of each variant, departure probability).

Input: a sweep's ``results.parquet`` (one row per draw and variant; :mod:`bench.studies.sweep`).
Per variant:

* ``p_departure``: departed draws / finished draws, with the exact two-sided
  Clopper-Pearson interval at :data:`CONFIDENCE` (from the beta distribution; valid for
  any count, including 0 and n, unlike the normal approximation);
* percentiles :data:`PERCENTILES` of ``rms_tracking_error`` and ``peak_tracking_error``
  (rad for the flying wing) over *all* finished draws, a departed draw counting as an
  infinite error (its log stops at the departure, so its error is not comparable): a
  percentile above the share of draws that flew is reported as ``inf``;
* the same percentiles over the draws that flew only (``*_flown``).

Cases recorded as ``error`` (they could not be flown, e.g. a draw that cannot trim) are
counted apart and left out of the statistics.

``bench sweep`` writes them for a sweep file with ``monte_carlo: true``; for a table already
flown::

    python -m bench.studies.sweep.monte_carlo runs/sweeps/monte_carlo_600      # -> monte_carlo.csv, .json, .png

Each file is written whole or not at all (:mod:`bench.io.atomic_files`).

This module computes; :func:`write_figure` is the only part that imports matplotlib.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from bench.io.atomic_files import atomic_write, atomic_write_text, strict_json

#: Two-sided confidence level of the departure-probability interval.
CONFIDENCE = 0.95
#: Percentiles of the error metrics reported.
PERCENTILES = (5, 25, 50, 75, 95, 99)
#: Error metrics summarised.
METRICS = ("rms_tracking_error", "peak_tracking_error")


def clopper_pearson(k: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Exact two-sided interval of a binomial proportion ``k / n``.

    ``lower = Beta(a/2; k, n-k+1)``, ``upper = Beta(1-a/2; k+1, n-k)`` with ``a = 1 - confidence``
    (0 and 1 at the ends).
    """
    if n <= 0 or not 0 <= k <= n:
        raise ValueError(f"need 0 <= k <= n and n > 0, got k = {k}, n = {n}")
    a = 1.0 - confidence
    lo = 0.0 if k == 0 else float(stats.beta.ppf(a / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(stats.beta.ppf(1 - a / 2, k + 1, n - k))
    return lo, hi


def _metric(rows: pd.DataFrame, metric: str) -> np.ndarray:
    """The metric per row as floats; NaN throughout when no case of the table flew far enough
    to have it (every case an error: the table then has no metric columns)."""
    if metric not in rows.columns:
        return np.full(len(rows), np.nan)
    return pd.to_numeric(rows[metric], errors="coerce").to_numpy(dtype=float)


def _errors(rows: pd.DataFrame, metric: str) -> np.ndarray:
    """The metric per draw, a departed draw as +inf."""
    return np.where(rows["departed"].to_numpy(dtype=bool), np.inf, _metric(rows, metric))


def percentiles(values: np.ndarray, qs=PERCENTILES) -> dict[str, float]:
    """``{"p5": ..}`` by the 'inverted_cdf' rule (an actual draw, so +inf stays +inf)."""
    if values.size == 0:
        return {f"p{q}": float("nan") for q in qs}
    v = np.sort(values)                # the smallest draw with at least q % of the draws at or below
    return {f"p{q}": float(v[min(v.size - 1, max(0, math.ceil(q / 100 * v.size) - 1))]) for q in qs}


def summarise(table: pd.DataFrame, confidence: float = CONFIDENCE) -> pd.DataFrame:
    """One row per variant: draws, departures, ``p_departure`` and its interval, percentiles."""
    rows = []
    for variant, group in table.groupby("variant", sort=False):
        finished = group[group["status"].isin(["ok", "departed"])]
        n, k = len(finished), int(finished["departed"].astype(bool).sum())
        row = {"variant": variant, "draws": n, "departed": k,
               "not_flown": int(len(group) - n),
               "p_departure": k / n if n else float("nan")}
        row["p_departure_lo"], row["p_departure_hi"] = clopper_pearson(k, n, confidence) if n else (
            float("nan"), float("nan"))
        flown = finished[~finished["departed"].astype(bool)]
        for metric in METRICS:
            for key, v in percentiles(_errors(finished, metric)).items():
                row[f"{metric}_{key}"] = v
            for key, v in percentiles(_metric(flown, metric)).items():
                row[f"{metric}_{key}_flown"] = v
        rows.append(row)
    return pd.DataFrame(rows)


def paired(table: pd.DataFrame, a: str = "augmented", b: str = "baseline",
           metric: str = "rms_tracking_error") -> dict:
    """Draw-by-draw comparison of two variants flown on the same draws (same ``case`` order):
    how often each departs alone, and the share of draws both fly where ``a`` has the smaller error.

    Draws are matched by their parameters and, for a point drawn more than once (whole-number
    or stepped keys), by its occurrence: every draw counts once."""
    t = table[table["status"].isin(["ok", "departed"])]
    cols = list(table.columns)
    key = cols[cols.index("variant") + 1:cols.index("status")]     # the varied keys (bench.studies.sweep)

    def by_draw(variant: str) -> pd.DataFrame:
        rows = t[t["variant"] == variant]
        return rows.assign(_occurrence=rows.groupby(key).cumcount()).set_index([*key, "_occurrence"])
    A, B = by_draw(a), by_draw(b)
    both = A.index.intersection(B.index)
    A, B = A.loc[both], B.loc[both]
    da, db = A["departed"].astype(bool).to_numpy(), B["departed"].astype(bool).to_numpy()
    flew = ~da & ~db
    ea, eb = _metric(A, metric), _metric(B, metric)
    return {"draws": int(len(both)), f"only_{a}_departs": int(np.sum(da & ~db)),
            f"only_{b}_departs": int(np.sum(db & ~da)), "both_depart": int(np.sum(da & db)),
            "both_fly": int(np.sum(flew)),
            f"{a}_smaller_{metric}_share": float(np.mean(ea[flew] < eb[flew])) if flew.any() else float("nan"),
            f"median_ratio_{metric}": float(np.median(ea[flew] / eb[flew])) if flew.any() else float("nan")}


def write_figure(table: pd.DataFrame, summary: pd.DataFrame, path: Path, title: str = "") -> Path:
    """Empirical CDFs of rms and peak error per variant (departed draws at +inf, so each curve
    tops out at 1 - p_departure), and p_departure with its interval."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2), gridspec_kw={"width_ratios": [2, 2, 1]})
    colors = {}
    for ax, metric in zip(axes[:2], METRICS):
        positive = False
        for i, (variant, group) in enumerate(table.groupby("variant", sort=False)):
            finished = group[group["status"].isin(["ok", "departed"])]
            e = np.sort(_errors(finished, metric))
            n = e.size
            if not n:
                continue
            finite = e[np.isfinite(e)]
            positive = positive or bool(np.any(finite > 0))
            line, = ax.step(finite, np.arange(1, finite.size + 1) / n, where="post",
                            label=f"{variant} ({n - finite.size}/{n} departed)")
            colors[variant] = line.get_color()
            ax.axhline(finite.size / n, color=line.get_color(), lw=0.6, ls=":")
        if positive:       # a log axis needs a positive error (all departed, or all exact: linear)
            ax.set_xscale("log")
        ax.set_xlabel(f"{metric}" + (" (log)" if positive else ""))
        ax.set_ylabel("share of draws (departed: never reached)")
        ax.set_ylim(0, 1.02)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    ax = axes[2]
    x = np.arange(len(summary))
    p = summary["p_departure"].to_numpy()
    err = np.vstack([p - summary["p_departure_lo"].to_numpy(), summary["p_departure_hi"].to_numpy() - p])
    ax.bar(x, p, color=[colors.get(v, "grey") for v in summary["variant"]], alpha=0.7)
    ax.errorbar(x, p, yerr=err, fmt="none", ecolor="black", capsize=6)
    ax.set_xticks(x, summary["variant"])
    ax.set_ylabel(f"P(departure), {CONFIDENCE:.0%} Clopper-Pearson")
    ax.set_ylim(0, max(0.05, float(np.nanmax(summary["p_departure_hi"]))) * 1.15)
    ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle(title or "Monte Carlo")
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=120, format="png"))
    plt.close(fig)
    return path


def analyse(sweep_dir: Path, out_dir: Path | None = None, figure: bool = True,
            table: pd.DataFrame | None = None) -> dict:
    """Write ``monte_carlo.csv``, ``.json`` (and ``.png``) of a sweep's table (``table``, or
    ``sweep_dir/results.parquet`` read back)."""
    sweep_dir = Path(sweep_dir)
    out = Path(out_dir) if out_dir else sweep_dir
    out.mkdir(parents=True, exist_ok=True)
    if table is None:
        table = pd.read_parquet(sweep_dir / "results.parquet")
    summary = summarise(table)
    variants = list(summary["variant"])
    pair = paired(table) if {"augmented", "baseline"} <= set(variants) else None
    atomic_write(out / "monte_carlo.csv", lambda tmp: summary.to_csv(tmp, index=False))
    records = [{k: (v.item() if isinstance(v, np.generic) else v) for k, v in r.items()}
               for r in summary.to_dict(orient="records")]
    figure = bool(figure and summary["draws"].sum())   # no draw flown: no distribution to draw
    result = {"sweep_dir": str(sweep_dir), "confidence": CONFIDENCE, "summary": records, "paired": pair,
              "figure": figure}
    # an infinite percentile (beyond the draws that flew) is written as JSON's Infinity
    atomic_write_text(out / "monte_carlo.json", strict_json(result, indent=1) + "\n")
    if figure:
        write_figure(table, summary, out / "monte_carlo.png", title=f"Monte Carlo: {sweep_dir.name}")
    return result


def format_summary(summary: pd.DataFrame) -> str:
    lines = []
    for r in summary.itertuples(index=False):
        lines.append(f"{r.variant:<10} P(departure) = {r.departed}/{r.draws} = {r.p_departure:.3f} "
                     f"[{r.p_departure_lo:.3f}, {r.p_departure_hi:.3f}] ({CONFIDENCE:.0%} Clopper-Pearson)"
                     + (f"; {r.not_flown} not flown" if r.not_flown else ""))
        for metric in METRICS:
            vals = ", ".join(f"p{q} {getattr(r, f'{metric}_p{q}'):.4g}" for q in PERCENTILES)
            lines.append(f"  {metric}: {vals}")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.studies.sweep.monte_carlo", description=__doc__.split("\n")[0])
    parser.add_argument("sweep_dir", help="a sweep's output directory (with results.parquet)")
    parser.add_argument("--out", help="where to write monte_carlo.* (default: the sweep directory)")
    parser.add_argument("--no-plots", action="store_true")
    args = parser.parse_args(argv)
    if not (Path(args.sweep_dir) / "results.parquet").is_file():
        print(f"error: {args.sweep_dir}: no results.parquet (run the sweep first)", file=sys.stderr)
        return 2
    result = analyse(Path(args.sweep_dir), Path(args.out) if args.out else None, not args.no_plots)
    print(format_summary(pd.DataFrame(result["summary"])))
    if result["paired"]:
        print("paired:", strict_json(result["paired"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())


__all__ = ["clopper_pearson", "percentiles", "summarise", "paired", "analyse", "write_figure"]
