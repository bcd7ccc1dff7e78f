"""The report's robustness section: the recorded delay margins and Monte Carlo departures.

``bench reproduce`` judges the paper's claims on undelayed runs of the nominal aircraft.
What the flight cases tolerate (a transport delay in the loop, uncertain aerodynamics and
actuators, noise, turbulence) changes what those verdicts mean, but it takes many runs
(a delay-margin bisection per case and gain, 600 Monte Carlo flights), so it is not flown
by every reproduction: it was measured once, by the commands below, and recorded in
``data/investigation/`` (explained in ``data/flight_investigation.md``).  This module
reads those tables and renders them with the command that reproduces each row.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Sequence

from bench.resources import DATA_DIR

#: the recorded tables (copied from the commands' outputs)
DELAY_MARGIN_CSV = DATA_DIR / "investigation" / "delay_margin.csv"
MONTE_CARLO_CSV = DATA_DIR / "investigation" / "monte_carlo_600_summary.csv"
#: the command that reproduces :data:`MONTE_CARLO_CSV`
MONTE_CARLO_COMMAND = "bench sweep monte_carlo_600 --workers 2 --out runs/mc600"   # + its statistics
#: where the numbers are explained
INVESTIGATION = "data/flight_investigation.md"


def _rows(path: Path) -> list[dict]:
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except OSError:
        return []


def _num(text: str) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def delay_margin_command(row: dict, shipped_gamma: float | None = None) -> str:
    """The ``bench delay-margin`` command behind one row of :data:`DELAY_MARGIN_CSV`.

    The command flies the baseline and the augmented autopilot of the speed's augmented
    case; a row of a learning rate ``gamma`` other than ``shipped_gamma`` (the shipped
    case's) sets both NN rates to it.
    """
    cmd = f"bench delay-margin flying_wing_{row['speed_fps']}_augmented"
    gamma = (row.get("gamma") or "").strip()
    if row.get("variant") == "augmented" and gamma and _num(gamma) != shipped_gamma:
        cmd += f" --set nn.gamma1={gamma} --set nn.gamma2={gamma}"
    return cmd


def _margin_cell(row: dict) -> str:
    if row.get("status") == "fails_without_delay":
        dep = _num(row.get("failing_run_departed_at_s"))
        return "none: departs without delay" + (f" (t = {dep:.1f} s)" if math.isfinite(dep) else "")
    return f"{_num(row['margin_ms']):g}"


def render_robustness(delay_csv: Path = DELAY_MARGIN_CSV, monte_carlo_csv: Path = MONTE_CARLO_CSV,
                      shipped_gamma: dict | None = None, judged_600: Sequence[str] = ()) -> list[str]:
    """Markdown lines of the robustness section (empty when neither table can be read).

    Parameters
    ----------
    delay_csv, monte_carlo_csv : the recorded tables
    shipped_gamma : speed in ft/s (str) -> the learning rate of that speed's shipped
        augmented case, to mark its row; None marks none
    judged_600 : ids of the claims that judge the 600-ft/s augmented case, named in the
        sentence that reads the numbers against them
    """
    delays, mc = _rows(delay_csv), _rows(monte_carlo_csv)
    if not delays and not mc:
        return []
    shipped_gamma = shipped_gamma or {}
    L = ["## Robustness: what the verdicts above do not test\n",
         "The claims are judged on undelayed flights of the nominal aircraft. How much delay the "
         "flight cases tolerate, and how often they depart under uncertain aerodynamics, actuators, "
         "noise and turbulence, takes many flights, so this command does not fly it: it was measured "
         f"once with the commands below and recorded in `data/investigation/` (explained in "
         f"`{INVESTIGATION}`). These are recorded numbers, not this run's.\n"]
    if delays:
        L += ["**Delay margin**: the largest transport delay at the elevon command with which the "
              "100-s doublet train flies without departing and with peak |alpha - alpha_model| within "
              "100 % of the peak of alpha_model (`bench/studies/delay_margin.py`; flown at dt = 1 ms, bisected "
              "to 1 ms). Source: `data/investigation/delay_margin.csv`.\n",
              "| speed [ft/s] | autopilot | NN rate gamma | delay margin [ms] | linear prediction [ms] "
              "| undelayed peak error [% of peak y_m] | reproduce with |",
              "|---|---|---|---|---|---|---|"]
        for r in delays:
            gamma = (r.get("gamma") or "").strip()
            shipped = gamma and _num(gamma) == shipped_gamma.get(r["speed_fps"])
            lin = _num(r.get("linear_minus_zoh_ms"))
            L.append(f"| {r['speed_fps']} | {r['variant']} | {(gamma + (' (shipped)' if shipped else '')) or '-'} "
                     f"| {_margin_cell(r)} | {f'{lin:g}' if math.isfinite(lin) else '-'} "
                     f"| {_num(r.get('undelayed_peak_error_pct')):g} | `{delay_margin_command(r, shipped_gamma.get(r['speed_fps']))}` |")
        L.append("")
    if mc:
        L += ["**Monte Carlo at 600 ft/s** (`monte_carlo_600`): both autopilots fly the same draws of "
              "uncertain pitch aerodynamics, actuator bandwidth and damping, a 0-20 ms delay, sensor "
              "noise and light turbulence (the draws' ranges and reasons are in the sweep file). "
              "Source: `data/investigation/monte_carlo_600_summary.csv`; reproduce with "
              f"`{MONTE_CARLO_COMMAND}`.\n",
              "| autopilot | draws | departed | P(departure) [95 % Clopper-Pearson] "
              "| rms tracking error p50 of the draws that flew [rad] |",
              "|---|---|---|---|---|"]
        for r in mc:
            L.append(f"| {r['variant']} | {r['draws']} | {r['departed']} | {_num(r['p_departure']):.3f} "
                     f"[{_num(r['p_departure_lo']):.3f}, {_num(r['p_departure_hi']):.3f}] "
                     f"| {_num(r.get('rms_tracking_error_p50_flown')):.3g} |")
        L.append("")
    L.extend(_reading(delays, mc, shipped_gamma, judged_600))
    return L


def _reading(delays: list[dict], mc: list[dict], shipped_gamma: dict, judged: Sequence[str]) -> list[str]:
    """What the recorded numbers say about the 600-ft/s verdict (nothing when a number is missing)."""
    def margin(variant, gamma=None):
        for r in delays:
            if (r["speed_fps"] == "600" and r["variant"] == variant and r.get("status") == "found"
                    and (gamma is None or _num(r.get("gamma")) == gamma)):
                return _num(r["margin_ms"])
        return None
    if "600" not in shipped_gamma:
        return []
    base, aug = margin("baseline"), margin("augmented", shipped_gamma["600"])
    runs = {r["variant"]: r for r in mc}
    if base is None or aug is None or not {"baseline", "augmented"} <= set(runs):
        return []
    b, a = runs["baseline"], runs["augmented"]
    return [f"Read the 600-ft/s verdicts with these: the shipped augmented autopilot keeps {aug:g} ms "
            f"of the baseline's {base:g} ms delay margin, and departs on {a['departed']} of "
            f"{a['draws']} Monte Carlo draws against {b['departed']} of {b['draws']} for the baseline. "
            + (f"A verdict on {', '.join(f'`{c}`' for c in judged)} is a verdict on the nominal, "
               "undelayed aircraft." if judged else "") + "\n"]
