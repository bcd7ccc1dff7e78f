"""The paper's claims judged from the logs: one function per claim ``kind`` (:data:`VERDICTS`).

Verdicts are computed from the measured numbers each time, never stored."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np

from bench.analysis.compare import RunLog, max_response_difference
from bench.analysis.metrics import run_metrics
from bench.report.cases import CaseResult
from bench.report.paper import FAILS, HOLDS, NOT_JUDGED, NOT_RUN, PARTIAL, UNAVAILABLE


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
        still = [n for n, run in runs.items() if not _metrics(run)["peak_y_model"] > 0]
        if still:   # every claim is judged against the response: none to judge against
            out.append(ClaimVerdict(dict(claim), f"{', '.join(still)}: the response model never "
                                    "left zero (no command in the run: shortened too far?)", NOT_JUDGED))
            continue
        measured, verdict = VERDICTS[claim["kind"]](claim, runs)
        out.append(ClaimVerdict(dict(claim), measured, verdict))
    return out
