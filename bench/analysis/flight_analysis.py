"""Linear analysis of the alpha autopilot at the flight condition it is flown at.

Units: rad, rad/s, s.  Everything here is computed from the aircraft's own
linearisation (``bench.sim.linearize``) at the scenario's trim point and the
design (``controllers.alpha_autopilot``) made at the design point.

- Loop margins of the baseline: the short-period model of Eq. (41) at the
  flight condition, in series with the linear second-order actuator, closed
  by the inversion + PI, the loop broken at the elevon command.
  A scenario's own transport delay (``uncertainty.transport_delay_s``) sits at the
  plant input, as :mod:`bench.sim.uncertainty` flies it (:func:`transport_delay`).
- Eq. (25)-(27) for the outer-loop plant of Eq. (49): the design input vector
  ``b = [0, 1/tau_q]`` against the true ``f_u = d[alpha_dot, q_dot]/d q_c``.
"""

from __future__ import annotations

import math

import control
import numpy as np

from controllers.alpha_autopilot import AlphaLoopDesign, PitchRateInversion, ShortPeriodDerivatives
from controllers.closed_loop import contraction_measure, control_power_ratio


#: Order of the Pade approximant that stands for a transport delay in a linear loop: at the
#: phase crossover of the shipped loops with delays up to 0.1 s (w tau < 3) its phase is
#: exact to better than 1e-4 deg (tests/test_flight_analysis.py checks it against e^(-jw tau)).
PADE_ORDER = 6


def transport_delay(delay_s: float, order: int = PADE_ORDER) -> control.StateSpace:
    """``e^(-s tau)`` as its Pade approximant, realised in the delay's own time scale.

    ``control.pade`` gives the approximant of ``e^(-s' )`` in ``s' = s tau``; its
    realisation ``(A, B, C, D)`` becomes ``(A / tau, B / tau, C, D)``, which keeps the
    coefficients of order one however short the delay (written in ``s`` they span
    ``tau^-order``). ``tau = 0`` is the identity.
    """
    if delay_s == 0.0:
        return control.ss([], [], [], [[1.0]])
    num, den = control.pade(1.0, order)
    unit = control.ss(control.tf(num, den))
    return control.ss(unit.A / delay_s, unit.B / delay_s, unit.C, unit.D)


def short_period_plant(d: ShortPeriodDerivatives) -> control.StateSpace:
    """Eq. (41): elevon position (rad) -> [alpha, q] (rad, rad/s)."""
    return control.ss(d.A, d.B, np.eye(2), np.zeros((2, 1)))


def actuator_model(wn_rad_s: float, zeta: float) -> control.StateSpace:
    """Linear part of the elevon actuator: ``wn^2 / (s^2 + 2 zeta wn s + wn^2)``."""
    return control.ss(control.tf([wn_rad_s ** 2], [1.0, 2.0 * zeta * wn_rad_s, wn_rad_s ** 2]))


def autopilot_feedback(design: AlphaLoopDesign, inversion: PitchRateInversion) -> control.StateSpace:
    """Baseline controller from [alpha, q] to the elevon command, command held at 0.

    ``phi_dot = -alpha``, ``q_c = K_p K_i phi - K_p alpha``,
    ``delta_c = g_a alpha + g_q q + g_c q_c``.
    """
    g_a, g_q, g_c = inversion.gains
    kp, ki = design.k_p, design.k_i_per_s
    return control.ss([[0.0]], [[-1.0, 0.0]], [[g_c * kp * ki]], [[g_a - g_c * kp, g_q]])


def baseline_loop(true_derivs: ShortPeriodDerivatives, design: AlphaLoopDesign,
                  inversion: PitchRateInversion, wn_rad_s: float,
                  zeta: float) -> tuple[control.StateSpace, control.StateSpace, control.StateSpace]:
    """``(L, P, K)``: return ratio ``L = -K P`` at the elevon command (SISO, rad/rad), the plant
    ``P`` (actuator + Eq. 41: elevon command -> [alpha, q]) and the controller ``K``."""
    with np.errstate(over="ignore", invalid="ignore"):    # refused by margins_of_loop, by name
        P = control.series(actuator_model(wn_rad_s, zeta), short_period_plant(true_derivs))
        K = autopilot_feedback(design, inversion)
        return -control.series(P, K), P, K


def stability_margins(L: control.StateSpace, returnall: bool = False) -> tuple:
    """``(gm, pm, w_pc, w_gc)`` of ``control.stability_margins`` (gain margin as a ratio,
    phase margin deg, phase and gain crossovers rad/s; arrays of every crossing with
    ``returnall``).  Its 'poly' method also solves for the stability margin, unused here,
    whose polynomial overflows at the loop orders a delay brings (above 10): that warning
    is silenced, the crossings are unaffected."""
    with np.errstate(over="ignore"):
        gm, pm, _, w_pc, w_gc, _ = control.stability_margins(L, returnall=returnall)
    return gm, pm, w_pc, w_gc


def linear_gain_margins(L) -> dict:
    """Upward and downward gain margins of a SISO return ratio ``L`` (negative feedback), dB.

    Returns plain data: ``upper_db`` (smallest phase-crossover gain above 1) and ``lower_db``
    (largest below 1, negative), each None when there is none (infinite margin that way), the
    phase-crossover frequencies (rad/s), and whether the linear loop is stable at ``k = 1``.
    """
    gm, _, w_pc, _ = stability_margins(L, returnall=True)
    stable = bool(np.max(control.poles(control.feedback(L, 1)).real) < 0)
    return {**gain_margins_at(gm, w_pc), "linear_closed_loop_stable": stable}


def gain_margins_at(gm, w_pc) -> dict:
    """``upper_db``/``lower_db`` and their crossovers (:func:`linear_gain_margins`) from every
    phase crossing of a loop: the gains ``gm`` (ratios) at the crossings ``w_pc`` (rad/s)."""
    gm, w_pc = np.atleast_1d(gm).astype(float), np.atleast_1d(w_pc).astype(float)
    ok = np.isfinite(gm) & (gm > 0) & np.isfinite(w_pc)
    gm, w_pc = gm[ok], w_pc[ok]
    up, down = gm > 1.0, gm < 1.0

    def _db(mask, pick):
        if not np.any(mask):
            return None, None
        i = np.flatnonzero(mask)[pick(gm[mask])]
        return float(20.0 * math.log10(gm[i])), float(w_pc[i])

    upper_db, w_up = _db(up, np.argmin)
    lower_db, w_down = _db(down, np.argmax)
    return {"upper_db": upper_db, "upper_crossover_rad_s": w_up,
            "lower_db": lower_db, "lower_crossover_rad_s": w_down}


def loop_margins(true_derivs: ShortPeriodDerivatives, design: AlphaLoopDesign,
                 inversion: PitchRateInversion, wn_rad_s: float, zeta: float,
                 transport_delay_s: float = 0.0) -> dict:
    """Gain/phase margins with the loop broken at the elevon command (:func:`baseline_loop`),
    the scenario's own transport delay in front of the plant (:func:`margins_of_loop`)."""
    _, P, K = baseline_loop(true_derivs, design, inversion, wn_rad_s, zeta)
    return margins_of_loop(P, K, transport_delay_s)


def margins_of_loop(P: control.StateSpace, K: control.StateSpace, transport_delay_s: float = 0.0) -> dict:
    """Gain/phase margins of the loop ``L = -K D P`` broken at the plant input, where ``D`` is
    the transport delay (:func:`transport_delay`) and ``K`` is closed with positive sign.

    Returns plain data: the gain margins upward (``gain_margin_db``: the smallest
    phase-crossover gain above 1, at ``phase_crossover_rad_s``) and downward
    (``gain_margin_down_db``, negative: the largest below 1, which a loop around an unstable
    plant has), each None where no gain that way destabilises (:func:`linear_gain_margins`),
    the phase margin (deg) at the gain crossover (rad/s), the largest real part of the
    closed-loop poles (1/s), and the delay they include (s).
    """
    with np.errstate(over="ignore", invalid="ignore"):    # an overflow is refused just below
        Pd = control.series(transport_delay(transport_delay_s), P) if transport_delay_s else P
        L = -control.series(Pd, K)
    if not all(np.isfinite(M).all() for M in (L.A, L.B, L.C, L.D)):
        raise ValueError("the loop L = -K P broken at the plant input has entries beyond double precision "
                         "(a gain in the loop, or at the plant input, too large to compute with): it has no "
                         "margins")
    gm, pm, w_pc, w_gc = stability_margins(L, returnall=True)   # every crossing, found once
    gains = gain_margins_at(gm, w_pc)      # upward, and downward (an unstable plant's), apart
    pm, w_gc = np.atleast_1d(pm), np.atleast_1d(w_gc)
    i = int(np.argmin(np.abs(pm))) if pm.size else None   # python-control's one phase margin:
    pm, w_gc = (pm[i], w_gc[i]) if i is not None else (math.inf, math.nan)   # the nearest 0 deg
    poles = control.poles(control.feedback(Pd, K, sign=+1))

    def _finite(v):
        return float(v) if np.isfinite(v) else None

    return {
        "gain_margin_db": gains["upper_db"],
        "gain_margin_down_db": gains["lower_db"],
        "gain_margin_down_crossover_rad_s": gains["lower_crossover_rad_s"],
        "phase_margin_deg": _finite(pm),
        "phase_crossover_rad_s": gains["upper_crossover_rad_s"],
        "gain_crossover_rad_s": _finite(w_gc),
        "max_closed_loop_real_part_per_s": float(np.max(poles.real)),
        "linear_closed_loop_stable": bool(np.max(poles.real) < 0.0),
        "transport_delay_s": float(transport_delay_s),
    }


def outer_loop_fu(true_derivs: ShortPeriodDerivatives, inversion: PitchRateInversion) -> np.ndarray:
    """``f_u`` of the outer-loop plant: ``d[alpha_dot, q_dot] / d q_c`` through the inversion."""
    g_c = inversion.gains[2]
    return np.array([[true_derivs.z_delta_over_u0_per_s * g_c], [true_derivs.m_delta_per_s2 * g_c]])


def contraction_analysis(true_derivs: ShortPeriodDerivatives, design: AlphaLoopDesign,
                         inversion: PitchRateInversion) -> dict:
    """Eqs. (25) and (27) for the outer-loop plant at the flight condition."""
    _, B, _ = design.outer_loop_plant()
    f_u = outer_loop_fu(true_derivs, inversion)
    return {"contraction_measure_eq25": contraction_measure(B, f_u),
            "control_power_ratio_eq27": control_power_ratio(B, f_u)}
