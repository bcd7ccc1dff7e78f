"""The evaluation scorecard as files: ``scorecard.json``, ``scorecard.md``, ``scorecard.png``
(one figure comparing the variants at a glance) and ``scorecard.html``.

Input: the plain-data scorecard of :func:`bench.report.evaluate.evaluate` (one entry per variant,
one entry per measure).  Units: margins in ms and dB, errors in % of the peak of the reference
model's response, probabilities as fractions with their 95 % interval.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

from bench.io.atomic_files import atomic_write, atomic_write_text, strict_json

JSON_FILE, MD_FILE, FIGURE_FILE, HTML_FILE = "scorecard.json", "scorecard.md", "scorecard.png", "scorecard.html"
#: Colours of the variants, in scorecard order (the baseline first, grey).
COLOURS = ("#7f7f7f", "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e")


def _num(value: Any, fmt: str = ".3g", unit: str = "") -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:{fmt}}{unit}"


def _margin_ms(m: Mapping | None) -> str:
    if not m:
        return "not run"
    if m["status"] == "fails_without_delay":
        return "0 (fails without delay)"
    if m["status"] == "cannot_be_judged":
        return "cannot be judged (y_model never moves)"
    text = f"{1e3 * m['margin_s']:.1f}"
    return f"> {text}" if m["status"] == "above_max" else text


def _margin_db(m: Mapping | None) -> str:
    if not m:
        return "not run"
    if m["status"] == "fails_at_unity":
        return "0 (fails as designed)"
    if m["status"] == "cannot_be_judged":
        return "cannot be judged (y_model never moves)"
    text = f"{m['margin_db']:+.2f}"
    text = f"beyond {text}" if m["status"] == "above_max" else text
    return text + (f" ({m['fails_by']})" if m.get("fails_by") else "")


def _p_departure(mc: Mapping | None) -> str:
    if not mc:
        return "not run"
    return (f"{mc['p_departure']:.3f} [{mc['p_departure_lo']:.3f}, {mc['p_departure_hi']:.3f}] "
            f"of {int(mc['draws'])}")


def _draws(card: Mapping) -> str:
    """The Monte Carlo budget as a phrase: the draws flown per variant (the budget, or the
    ranges file's own count), or that none were."""
    flown = {int(v["monte_carlo"]["draws"]) for v in card["variants"].values() if v.get("monte_carlo")}
    if flown:
        return "/".join(str(n) for n in sorted(flown)) + " draws per variant"
    n = card["budgets"]["monte_carlo_draws"]
    if card.get("ranges") is None and n != 0:
        return "not run (no ranges file for this aircraft: --ranges)"
    return "not run" if n == 0 else f"{n} draws per variant" if n > 0 else "the ranges file's draws"


def _search_runs(card: Mapping) -> str:
    n = card["budgets"]["search_runs"]
    if n != 0 and (card.get("ranges") is None or card.get("search_requirement") is None):
        return "not run (it needs a ranges file and a --requirement)"
    return "not run" if n == 0 else f"up to {n} runs"


def _delay_resolution(card: Mapping) -> str:
    """The delay margin's bisection step as a phrase: the budget's tolerance, or the scenario's
    own step when the budget bisects on it (the steps the jobs record)."""
    b = card["budgets"]
    if not b.get("delay_native_dt"):
        return f"to {1e3 * b['delay_tolerance_s']:g} ms"
    steps = sorted({v["delay_margin"]["dt_s"] for v in card["variants"].values()
                    if (v.get("delay_margin") or {}).get("dt_s")})
    return ("in the scenario's own steps" + (f" ({'/'.join(f'{1e3 * s:g}' for s in steps)} ms)" if steps else ""))


def _robust(value) -> str:
    """A robustness (NaN and infinities arrive as strings from JSON; None: not applicable)."""
    if value is None:
        return "n/a"
    try:
        return f"{float(value):.3g}"
    except (TypeError, ValueError):
        return str(value)


def _failure_cell(f: Mapping | None) -> str:
    if not f:
        return "-"
    if f["departed"]:
        return f"**departs** at {f['departure_time_s']:.1f} s"
    text = f"{f['peak_error_after_failure']:.3g}"
    if f.get("recovered") is not None:
        text += ", recovers" if f["recovered"] else ", **does not recover**"
    return text


def _unstable(linear: dict) -> bool:
    """Whether a baseline's linear prediction (delay or gain margin) is of a loop already
    unstable without delay at unit gain: its numbers (a delay margin of 0, less dt/2 below 0;
    gain margins of the unstable loop's crossings) are then no margins."""
    return linear.get("linear_closed_loop_stable") is False


def markdown(card: Mapping) -> str:
    """The scorecard as Markdown: the measures table, the failure table, what each means."""
    names = list(card["variants"])
    V = card["variants"]
    head = "| measure | " + " | ".join(f"baseline (`{Path(V[n]['scenario']).stem}`, no adaptive law)"
                                        if V[n]["law"] == "none" else f"{n} (`{Path(V[n]['scenario']).stem}`)"
                                        for n in names) + " |"
    rule = "|---|" + "---|" * len(names)

    def row(label, fn):
        return f"| {label} | " + " | ".join(fn(V[n]) for n in names) + " |"

    nominal = lambda v: v.get("nominal") or {}
    base = V[names[0]]
    lin_d = (base.get("delay_margin") or {}).get("linear") or {}
    lin_g = (base.get("gain_up") or {}).get("linear") or {}
    b = card["budgets"]
    lines = [f"# Scorecard: {', '.join(Path(s).stem for s in card['scenarios'])}", "",
             f"Budgets: Monte Carlo {_draws(card)}, worst-case search {_search_runs(card)}, delay margin {_delay_resolution(card)}, "
             f"gain margin to {b['gain_tolerance_db']:g} dB. Wall time {card.get('wall_time_s', float('nan')):.0f} s. "
             f"A run *flies* when it does not depart and its peak |y - y_model| stays below "
             f"{card['tracking_bound_pct']:g} % of the peak of y_model.", "",
             head, rule,
             row("peak \\|y - y_model\\|, % of peak y_model", lambda v: _num(nominal(v).get("peak_tracking_error_pct"))),
             row("rms \\|y - y_model\\| (output units)", lambda v: _num(nominal(v).get("rms_tracking_error"))),
             row("peak plant-input rate (units/s)", lambda v: _num(nominal(v).get("peak_u_rate_per_s"))),
             row("plant-input reversals per s", lambda v: _num(nominal(v).get("chatter_u_per_s"))),
             row("time-delay margin, ms", lambda v: _margin_ms(v.get("delay_margin"))),
             row("loop-gain margin up, dB", lambda v: _margin_db(v.get("gain_up"))),
             row("loop-gain margin down, dB", lambda v: _margin_db(v.get("gain_down"))),
             row("P(departure) [95 % interval] of draws", lambda v: _p_departure(v.get("monte_carlo"))),
             ]
    req_names = list(dict.fromkeys(r for n in names for r in (nominal(V[n]).get("requirements") or {})))
    for r in req_names:
        if all((nominal(V[n]).get("requirements") or {}).get(r) is None for n in names):
            continue               # e.g. recovery: read at a failure, and the nominal flight has none
        lines.append(row(f"robustness of `{r}` (nominal)", lambda v, r=r: _robust(
            (nominal(v).get("requirements") or {}).get(r))))
    if any("worst_case" in V[n] for n in names):
        lines.append(row(f"worst case of `{card.get('search_requirement')}` (robustness, runs)", lambda v: (
            f"{_robust(v['worst_case']['robustness'])} after {v['worst_case']['runs']} runs"
            + (" (**violates**)" if v['worst_case']['violated'] else "")
            if v.get("worst_case") else "not run")))
    lines.append("")
    if req_names:
        lines += [f"Robustness (`{card.get('requirements')}`, signal temporal logic, "
                  f"`bench/analysis/requirements.py`): the margin by which a run meets (> 0) or violates (< 0) "
                  f"a requirement, in the units of the signals it compares.", ""]
    if _unstable(lin_d) or _unstable(lin_g):    # no margins to predict: as delay-margin and gain-margin say
        lines += ["Linear prediction for the baseline (loop broken at the plant input): the linearised "
                  "loop is unstable without delay and at unit gain, so it predicts no margin.", ""]
    elif lin_d or lin_g:
        parts = []
        if lin_d.get("delay_margin_s") is not None:
            parts.append(f"delay margin {1e3 * lin_d['delay_margin_s']:.1f} ms "
                         f"({1e3 * lin_d['delay_margin_minus_zoh_s']:.1f} ms less the ZOH's dt/2)")
        if lin_g:
            up = "infinite" if lin_g.get("upper_db") is None else f"{lin_g['upper_db']:+.2f} dB"
            down = "infinite" if lin_g.get("lower_db") is None else f"{lin_g['lower_db']:+.2f} dB"
            parts.append(f"gain margin up {up}, down {down}")
        lines += [f"Linear prediction for the baseline (loop broken at the plant input): {'; '.join(parts)}.", ""]
        from bench.studies.delay_margin import beyond_linear_s
        dm = base.get("delay_margin") or {}
        beyond_s = dm and beyond_linear_s(dm["margin_s"], dm["status"], lin_d, dm["dt_s"])
        if beyond_s:
            lines += [f"The baseline's delay margin lies {1e3 * beyond_s:.1f} ms beyond the linear one: there its "
                      f"linear loop is unstable but diverges slowly, and the run ends before the error "
                      f"reaches the bound; a longer `duration_s` measures it closer.", ""]
    cases = list(dict.fromkeys(c for n in names for c in (V[n].get("failures") or {})))
    if cases:
        lines += ["## Failures", "",
                  "Each case flown from its start time; a cell gives the peak |y - y_model| after "
                  "the failure (the output's display unit: deg for the wing's alpha) or the "
                  "departure time. It *recovers* when it does not depart and its peak error over the "
                  "last manoeuvre exceeds that of the same variant flown without the failure by at "
                  "most a quarter of the command's amplitude (`bench/studies/failure_outcome.py`).", "",
                  "| failure case | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
        for c in cases:
            lines.append(f"| `{c}` | " + " | ".join(_failure_cell((V[n].get("failures") or {}).get(c))
                                                   for n in names) + " |")
        lines.append("")
    if card.get("ranges"):
        lines += [f"Monte Carlo and search ranges: `{card['ranges']}`.", ""]
    lines += [f"![scorecard]({FIGURE_FILE})", "",
              "What each measure is and how it is computed: `docs/evaluation.md`.", ""]
    return "\n".join(lines)


def _bars(ax, x, values, colours, fmt: str, **kw):
    """Bars labelled with their values; a missing value is written "not run" at the axis."""
    import numpy as np
    values = [float("nan") if v is None else float(v) for v in values]
    bars = ax.bar(x, np.nan_to_num(values), color=colours, **kw)
    for xi, v in zip(x, values):
        label = "not run" if not math.isfinite(v) else format(v, fmt)
        ax.annotate(label, (xi, 0.0 if not math.isfinite(v) else v), xytext=(0, 3 if v >= 0 or
                    not math.isfinite(v) else -11), textcoords="offset points", ha="center", fontsize=8)
    return bars


def write_figure(card: Mapping, path: Path) -> Path:
    """One figure: tracking, the two margins, P(departure) and the failure cases, per variant."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    V = card["variants"]
    names = list(V)
    colours = [COLOURS[i % len(COLOURS)] for i in range(len(names))]
    x = np.arange(len(names))
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.5))
    (a_err, a_dm, a_gm), (a_p, a_fail, a_txt) = axes

    def get(v, measure, key):
        value = (v.get(measure) or {}).get(key)
        return float("nan") if value is None else float(value)

    _bars(a_err, x, [get(V[n], "nominal", "peak_tracking_error_pct") for n in names], colours, ".3g")
    a_err.set_ylabel("peak |y - y_model| [% of peak y_model]")
    a_err.set_title("tracking (nominal)")

    _bars(a_dm, x, [1e3 * get(V[n], "delay_margin", "margin_s") for n in names], colours, ".1f")
    lin = (V[names[0]].get("delay_margin") or {}).get("linear") or {}
    if lin.get("delay_margin_s") is not None and not _unstable(lin):
        a_dm.axhline(1e3 * lin["delay_margin_s"], color="k", ls="--", lw=1, label="linear (baseline)")
        a_dm.legend(fontsize=8)
    a_dm.set_ylabel("time-delay margin [ms]")
    a_dm.set_title("time-delay margin")

    up = [get(V[n], "gain_up", "margin_db") for n in names]
    down = [get(V[n], "gain_down", "margin_db") for n in names]
    _bars(a_gm, x, up, colours, "+.2f")
    _bars(a_gm, x, down, colours, "+.2f", alpha=0.5)
    a_gm.axhline(0, color="k", lw=0.7)
    a_gm.margins(y=0.12)
    lin_g = (V[names[0]].get("gain_up") or {}).get("linear") or {}
    if lin_g.get("upper_db") is not None and not _unstable(lin_g):
        a_gm.axhline(lin_g["upper_db"], color="k", ls="--", lw=1, label="linear up (baseline)")
        a_gm.legend(fontsize=8)
    a_gm.set_ylabel("loop-gain margin [dB] (up solid, down light)")
    a_gm.set_title("loop-gain margin")

    p = [get(V[n], "monte_carlo", "p_departure") for n in names]
    lo = [get(V[n], "monte_carlo", "p_departure_lo") for n in names]
    hi = [get(V[n], "monte_carlo", "p_departure_hi") for n in names]
    yerr = np.array([[max(0.0, pi - l) for pi, l in zip(p, lo)], [max(0.0, h - pi) for pi, h in zip(p, hi)]])
    _bars(a_p, x, p, colours, ".3f", yerr=np.nan_to_num(yerr), capsize=4)
    a_p.set_ylim(0, 1)
    a_p.set_ylabel("P(departure), 95 % interval")
    a_p.set_title("Monte Carlo")

    cases = list(dict.fromkeys(c for n in names for c in (V[n].get("failures") or {})))
    if cases:
        width = 0.8 / len(names)
        cx = np.arange(len(cases))
        for i, n in enumerate(names):
            fails = V[n].get("failures") or {}
            vals = [fails.get(c, {}).get("peak_tracking_error_pct", float("nan")) for c in cases]
            dep = [bool(fails.get(c, {}).get("departed")) for c in cases]
            shown = [200.0 if d else min(v, 200.0) for v, d in zip(vals, dep)]
            bars = a_fail.bar(cx + (i - (len(names) - 1) / 2) * width, shown, width, color=colours[i])
            for bar, d in zip(bars, dep):
                if d:
                    bar.set_hatch("xx")
                    bar.set_edgecolor("k")
        a_fail.set_xticks(cx, cases, rotation=30, ha="right", fontsize=8)
        a_fail.set_ylim(0, 210)
        a_fail.set_ylabel("peak |y - y_model| [% of peak y_model]\n(hatched: departs; capped at 200)")
        a_fail.set_title("failure cases")
    else:
        a_fail.text(0.5, 0.5, "no failure set", ha="center", va="center", transform=a_fail.transAxes)
        a_fail.set_axis_off()

    for ax in (a_err, a_dm, a_gm, a_p):
        ax.set_xticks(x, names)
        ax.grid(True, axis="y", alpha=0.3)
    a_txt.set_axis_off()
    b = card["budgets"]
    a_txt.text(0.0, 1.0, "\n".join([
        "Scorecard of " + ", ".join(Path(s).stem for s in card["scenarios"]),
        f"flies: no departure, peak error < {card['tracking_bound_pct']:g} %",
        f"delay margin to {1e3 * b['delay_tolerance_s']:g} ms, gain to {b['gain_tolerance_db']:g} dB",
        f"Monte Carlo: {card.get('ranges') or 'not run'}",
        f"wall time {card.get('wall_time_s', float('nan')):.0f} s", "",
        f"worst case of {card.get('search_requirement') or '-'} (robustness < 0: violated):"]
        + [f"  {n}: " + (f"{_robust(V[n]['worst_case']['robustness'])} after "
                         f"{V[n]['worst_case']['runs']} runs" if V[n].get("worst_case") else "not run")
           for n in names]), va="top", fontsize=9, transform=a_txt.transAxes)
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=100, format="png"))
    plt.close(fig)
    return path


def write_scorecard(card: Mapping, out: Path) -> list[Path]:
    """Write the four files into ``out``, each whole, ``scorecard.json`` last: it marks the set
    finished (as a run's ``summary.json`` does), and the previous one is removed first, so a
    set cut short (Ctrl-C while the figure is drawn, a full disk) has no ``scorecard.json``
    rather than one beside the previous evaluation's figure and page.  Returns their paths
    (HTML only with the ``html`` extra; without it, a previous page is removed)."""
    from bench.report.render import write_html
    json_path, md_path = out / JSON_FILE, out / MD_FILE
    json_path.unlink(missing_ok=True)
    text = markdown(card)
    atomic_write_text(md_path, text)
    figure = write_figure(card, out / FIGURE_FILE)
    html = write_html(text, out / HTML_FILE, title="bench evaluate")
    if html is None:
        (out / HTML_FILE).unlink(missing_ok=True)
    atomic_write_text(json_path, strict_json(card, default=str, indent=1) + "\n")
    return [json_path, md_path, figure] + ([html] if html is not None else [])
