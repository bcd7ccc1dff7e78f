"""The theorem's bookkeeping: which assumptions of the paper's result a run meets or breaks.

The paper's stability result (ultimate boundedness of e and the weights) rests on:

- ``gains``: K_z > 0 and K_v > 0 in the robustifying term of Eq. (31), with nu_r applied;
- ``contraction``: the fixed-point condition of Eq. (25) (below 1; for one control,
  Eq. 27: ``0 < b'f_u / ||b||^2 < 2``): the design may not misjudge the control power
  by more than a factor of two;
- ``matching``: the model error lies in the range of B (the control matrix of the
  design model), so that the NN, acting through B, can cancel it;
- ``hidden_layer``: the NN approximates Delta (ideal weights with a bounded error on a
  compact set). A network whose hidden units all stay in their linear range is an
  affine function of its inputs (with a = 0.001, a constant: an adaptive bias), so
  the approximation assumption then holds only for a Delta affine in xbar.

Each entry is ``{"id", "assumption", "status", "detail"}`` with ``status`` one of
``meets``, ``breaks``, ``n/a`` (e.g. no NN) or ``unknown`` (the design facts do not
say).  Computed from the run's design facts (``summary["design"]``), its scenario and
what its adaptive law saw (``run_facts()``: the NN's hidden-layer slopes); :func:`theorem_assumptions` is what ``bench.flight.experiment`` puts into
``summary.json`` under ``assumptions``.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np
import pandas as pd

MEETS, BREAKS, NA, UNKNOWN = "meets", "breaks", "n/a", "unknown"

#: Matched when the part of the model error outside range(B) is below this fraction of
#: the design model's size ``||[A B]||_2``: 10x the accuracy to which the bench's
#: finite-difference derivatives agree with JSBSim's own linearisation (1e-5,
#: tests/test_jsbsim_plant.py), i.e. anything the derivatives resolve counts.
MATCHING_TOL_REL = 1e-4

#: A hidden unit is in its linear range when its slope ``sigma'`` varies by less than this
#: fraction over the run (the network is then affine in xbar to within that fraction).
LINEAR_SLOPE_VARIATION = 0.10


def _entry(id_: str, text: str, status: str, detail: str) -> dict:
    return {"id": id_, "assumption": text, "status": status, "detail": detail}


# ----------------------------------------------------------------------------- gains
def gains_entry(nn) -> dict:
    """K_z > 0 and K_v > 0 with nu_r applied (``nn`` is the scenario's ``nn`` section)."""
    text = "K_z > 0 and K_v > 0 (Eq. 31)"
    if not nn.enabled:
        return _entry("gains", text, NA, "no NN")
    if not nn.robust:
        return _entry("gains", text, BREAKS, "nu_r switched off (nn.robust false)")
    bad = [f"{k} = {v:g}" for k, v in (("K_z", nn.k_z), ("K_v", nn.k_v)) if not v > 0]
    if bad:
        return _entry("gains", text, BREAKS, ", ".join(bad) + " (no switching term)" * (nn.k_z == 0))
    return _entry("gains", text, MEETS, f"K_z = {nn.k_z:g}, K_v = {nn.k_v:g}")


# ------------------------------------------------------------------------ contraction
def contraction_entry(design: Mapping) -> dict:
    """Eq. (25) below 1 (Eq. 27 in (0, 2)), from the design facts."""
    text = "Eq. (25) < 1 (Eq. 27: 0 < b'f_u/||b||^2 < 2)"
    c = design.get("contraction_measure_eq25")
    if c is None:
        return _entry("contraction", text, UNKNOWN, "the true plant's f_u is not known for this plant")
    detail = f"Eq. (25) = {c:.3g}"
    r = design.get("control_power_ratio_eq27")
    if r is not None:
        detail += f", Eq. (27) = {r:.3g}"
    return _entry("contraction", text, MEETS if c < 1.0 else BREAKS, detail)


# --------------------------------------------------------------------------- matching
def unmatched_fraction(A_d, B_d, A_t, B_t) -> float:
    """``||(I - B B^+) [A_t - A_d, B_t - B_d]||_2 / ||[A_d, B_d]||_2``: the model error
    outside the range of the design's ``B``, relative to the design model's size."""
    A_d, B_d, A_t, B_t = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (A_d, B_d, A_t, B_t))
    proj = np.eye(B_d.shape[0]) - B_d @ np.linalg.pinv(B_d)
    diff = np.hstack([A_t - A_d, B_t - B_d])
    return float(np.linalg.norm(proj @ diff, 2) / np.linalg.norm(np.hstack([A_d, B_d]), 2))


def _simple_matrices(plant_type: str):
    """Coefficients (rows x1_dot, x2_dot; columns the monomials of EXPONENTS) of the
    design model and of the flown plant, and the design's B."""
    from bench.sim.plants.simple import B_NOMINAL, F_NOMINAL, F_TRUE
    F = {"simple_nominal": F_NOMINAL, "simple_true": F_TRUE}[plant_type]
    return F_NOMINAL, F, B_NOMINAL


def _flight_matrices(design: Mapping):
    """The design's ``A, B`` (Eq. 49, x = [alpha, q], u = q_c) and the change of the plant
    behind the inversion from the design point to the flight condition, added to them.

    The model error counted is that change (what the NN must cancel); the design
    model's own neglect of the fast zero of Eq. (42) is a modelling choice made at the
    design point, not an uncertainty of the flight condition.
    """
    from controllers.alpha_autopilot import AlphaLoopDesign, PitchRateInversion, ShortPeriodDerivatives
    d = ShortPeriodDerivatives(**design["design_point"]["derivatives"])
    t = ShortPeriodDerivatives(**design["flight_condition_derivatives"])
    loop = design["alpha_loop"]
    ald = AlphaLoopDesign(d, loop["omega_n_rad_s"], loop["zeta"])
    inv = PitchRateInversion(d, ald.tau_q_s)
    g_a, g_q, g_c = inv.gains
    A_d, B_d, _ = ald.outer_loop_plant()
    K = np.array([[g_a, g_q]])
    dA = (t.A + t.B @ K) - (d.A + d.B @ K)
    dB = (t.B - d.B) * g_c
    return A_d, B_d, A_d + dA, B_d + dB


def matching_entry(plant_type: str, design: Mapping) -> dict:
    """The model error in range(B), for the plants whose true model is known."""
    text = "matching condition (model error in range(B))"
    if plant_type.startswith("simple"):
        F_model, F, B = _simple_matrices(plant_type)
        diff = F - F_model
        proj = np.eye(B.shape[0]) - B @ np.linalg.pinv(B)
        off = float(np.linalg.norm(proj @ diff))
        status = MEETS if off == 0.0 else BREAKS
        return _entry("matching", text, status,
                      "Delta of Eq. (39) enters the x2 row only, which B drives" if status == MEETS
                      else f"unmatched coefficients, norm {off:.3g}")
    if plant_type in ("flying_wing", "jsbsim") and "flight_condition_derivatives" in design \
            and "alpha_loop" in design:                  # an aircraft flown by the alpha autopilot
        frac = unmatched_fraction(*_flight_matrices(design))
        status = MEETS if frac <= MATCHING_TOL_REL else BREAKS
        return _entry("matching", text, status,
                      f"design point -> flight condition change outside range(B): {100 * frac:.3g} % "
                      f"of ||[A B]|| (limit {100 * MATCHING_TOL_REL:g} %; short-period models, "
                      f"actuator not counted)")
    if "true_linearisation" in design and "matrices" in design:   # a polynomial plant, all measured
        m, t = design["matrices"], design["true_linearisation"]
        frac = unmatched_fraction(m["A"], m["B"], t["A"], t["B"])
        status = MEETS if frac <= MATCHING_TOL_REL else BREAKS
        return _entry("matching", text, status,
                      f"design model -> the plant linearised at the origin, change outside range(B): "
                      f"{100 * frac:.3g} % of ||[A B]|| (limit {100 * MATCHING_TOL_REL:g} %; the plant's "
                      f"terms of higher degree not counted)")
    return _entry("matching", text, UNKNOWN, "the true plant's model is not known to the bench")


# ------------------------------------------------------------------------ hidden layer
def hidden_layer_entry(nn_cfg, controller, frame: pd.DataFrame) -> dict:
    """Do the hidden units leave their linear range (is the NN more than affine)?  From the
    slopes the law saw in the run (:meth:`SharmaCaliseNN.run_facts`)."""
    text = "NN approximates a function (hidden units leave their linear range)"
    law = getattr(controller, "law", None)
    facts = law.run_facts() if law is not None else {}
    if not nn_cfg.enabled or "hidden_slope_variation" not in facts:
        return _entry("hidden_layer", text, NA, "no NN")
    if len(frame) < 2:
        return _entry("hidden_layer", text, UNKNOWN, "run too short")
    var = np.asarray(facts["hidden_slope_variation"])
    a = nn_cfg.activation_potential
    n_lin = int(np.sum(var < LINEAR_SLOPE_VARIATION))
    detail = (f"{n_lin} of {var.size} units linear (slope varies < {100 * LINEAR_SLOPE_VARIATION:g} %); "
              f"largest slope variation {100 * var.max():.3g} %, a = {a:g}")
    return _entry("hidden_layer", text, BREAKS if n_lin == var.size else MEETS, detail)


# ------------------------------------------------------------------------------- all
def theorem_assumptions(scenario, parts, frame: pd.DataFrame) -> list[dict]:
    """The assumptions of the paper's result for one run (see the module docstring).

    Parameters
    ----------
    scenario : bench.config.scenario.Scenario (validated)
    parts : bench.flight.build.Assembly of that scenario (its controller after the run)
    frame : the run's log
    """
    design: Mapping[str, Any] = parts.design
    return [gains_entry(scenario.nn), contraction_entry(design),
            matching_entry(scenario.plant.type, design),
            hidden_layer_entry(scenario.nn, parts.controller, frame)]


def status_text(entries) -> str:
    """Statuses only, for a table cell: ``gains breaks, contraction meets, ...``."""
    return ", ".join(f"{e['id']} {e['status']}" for e in entries or [])


def failing_design_checks(design: Mapping) -> list[str]:
    """One line per design check of the adaptive law that fails (``design["design_checks"]``
    of a summary, :meth:`controllers.adaptive.interface.AdaptiveLaw.checks`), e.g.
    ``sampled_robust_gain FAILS: value 2.05, limit 2, max_dt_s 0.000976``; [] when all hold."""
    out = []
    for name, check in (design.get("design_checks") or {}).items():
        if isinstance(check, Mapping) and check.get("holds") is False:
            facts = ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                              for k, v in check.items() if k != "holds" and v is not None)
            out.append(f"{name} FAILS: {facts}")
    return out
