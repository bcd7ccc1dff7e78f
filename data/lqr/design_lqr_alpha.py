"""Design an LQR alpha controller with integral action for the flying wing; write lqr_alpha_300.mat.

An existing linear controller that is *not* the paper's: linear-quadratic state
feedback on the short-period model of Eq. (41), augmented with the integral of
the alpha error, designed with python-control (``control.lqr``) on the
linearisation of our JSBSim flying wing at 300 ft/s, 5000 ft (from
``bench.sim.linearize``, never typed in).

Units: alpha in rad (deviation from trim), q in rad/s, elevon in rad
(deviation from trim, + trailing edge down), integral of the alpha error in rad s.

Design model, states ``z = [phi, alpha, q]`` with ``phi_dot = alpha_c - alpha``::

    phi_dot   = -alpha + alpha_c
    alpha_dot = Z_a/U0 alpha + q + Z_d/U0 delta
    q_dot     = M_a alpha + M_q q + M_d delta

LQR: ``delta = -K z = -k_phi phi - k_alpha alpha - k_q q``, minimising
``int z' Q z + delta' R delta``.  Weights by Bryson's rule (each term 1 at its
largest acceptable value; the reasons are the doublets the scenarios fly, +-2 deg
of alpha):

- ``phi``: 1 deg s of accumulated alpha error (e.g. a 0.5-deg error held 2 s);
- ``alpha``: 2 deg, the doublet amplitude: an excursion of a whole doublet is the limit;
- ``q``: 10 deg/s, a brisk but not violent pitch rate for a UCAV-class wing;
- elevon: 5 deg of deviation, a sixth of the 30-deg travel, for a 2-deg alpha step.

Written as the paper's matrices (Eqs. 6-9): inner loop the static state feedback
``D_xi = -[k_alpha, k_q]`` on ``y_xi = [alpha, q]`` (no A_xi, B_xi, C_xi), outer
loop the integrator ``A_phi = 0, B_phi = 1, C_phi = -k_phi`` with ``D_phi = 0``
(the command enters through the integrator only: the LQ servo without
feedforward, so the response has no extra zero); design plant Eq. (41) with
``C1 = [1, 0]``, ``C2 = I``.  The .mat also holds ``K_lqr, Q_lqr, R_lqr`` and the
design point for the reader; the bench ignores those.

Run from the project root: ``python data/lqr/design_lqr_alpha.py``.  It prints
the closed-loop poles and the gain and phase margins with the loop broken at the
elevon (design model alone, then with the bench's elevon actuator, and at the
600-ft/s flight condition).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import control
import numpy as np
import scipy.io

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench.analysis.flight_analysis import actuator_model, short_period_plant  # noqa: E402
from bench.sim.linearize import linearize_short_period  # noqa: E402
from bench.config.flying_wing import ActuatorConfig  # noqa: E402
from controllers.state_space import design_from_matrices, feedback_lti  # noqa: E402

DESIGN_SPEED_FPS = 300.0
DESIGN_ALTITUDE_FT = 5000.0
#: Bryson's-rule limits (reasons in the module docstring).
MAX_ALPHA_ERROR_INTEGRAL_RAD_S = math.radians(1.0)
MAX_ALPHA_RAD = math.radians(2.0)
MAX_Q_RAD_S = math.radians(10.0)
MAX_ELEVON_RAD = math.radians(5.0)

OUT_FILE = Path(__file__).resolve().parent / "lqr_alpha_300.mat"


def design(speed_fps: float = DESIGN_SPEED_FPS, altitude_ft: float = DESIGN_ALTITUDE_FT) -> dict:
    """The eleven matrices of the LQR design (plus ``K_lqr, Q_lqr, R_lqr``), plain arrays."""
    sp = linearize_short_period(speed_fps, altitude_ft)
    A, B = sp.A, sp.B
    C1 = np.array([[1.0, 0.0]])
    A_aug = np.block([[np.zeros((1, 1)), -C1], [np.zeros((2, 1)), A]])
    B_aug = np.vstack([np.zeros((1, 1)), B])
    Q = np.diag([1.0 / MAX_ALPHA_ERROR_INTEGRAL_RAD_S ** 2, 1.0 / MAX_ALPHA_RAD ** 2,
                 1.0 / MAX_Q_RAD_S ** 2])
    R = np.array([[1.0 / MAX_ELEVON_RAD ** 2]])
    K, _, _ = control.lqr(A_aug, B_aug, Q, R)
    K = np.asarray(K)
    k_phi, k_x = K[:, :1], K[:, 1:]
    return {"A": A, "B": B, "C1": C1, "C2": np.eye(2),
            "D_xi": -k_x,
            "A_phi": np.zeros((1, 1)), "B_phi": np.eye(1), "C_phi": -k_phi, "D_phi": np.zeros((1, 1)),
            "K_lqr": K, "Q_lqr": Q, "R_lqr": R,
            "design_speed_fps": speed_fps, "design_altitude_ft": altitude_ft,
            "_A_aug_minus_BK": A_aug - B_aug @ K}


def margins(P: control.StateSpace, K: control.StateSpace) -> str:
    """Gain and phase margins, loop broken at the elevon (controller sign is its own)."""
    gm, pm, _, w_pc, w_gc, _ = control.stability_margins(-control.series(P, K))
    gm_txt = "inf" if not np.isfinite(gm) else f"{20 * math.log10(gm):.1f} dB at {w_pc:.2f} rad/s"
    return f"gain margin {gm_txt}, phase margin {pm:.1f} deg at {w_gc:.2f} rad/s"


def main() -> None:
    mats = design()
    check = mats.pop("_A_aug_minus_BK")
    ctrl = design_from_matrices({k: v for k, v in mats.items() if k in
                                 ("A", "B", "C1", "C2", "D_xi", "A_phi", "B_phi", "C_phi", "D_phi")})
    A_hat = ctrl.closed_loop().A_hat
    if not np.allclose(A_hat, check, rtol=1e-12, atol=1e-12):   # Eq. (11) is the LQR loop
        raise SystemExit("Eq. (11) assembly differs from A_aug - B_aug K")
    K = mats["K_lqr"]
    print(f"LQR alpha controller at {DESIGN_SPEED_FPS:g} ft/s, {DESIGN_ALTITUDE_FT:g} ft")
    print(f"  K = [k_phi, k_alpha, k_q] = {np.array2string(K.ravel(), precision=4)} (rad/(rad s), rad/rad, rad/(rad/s))")
    print(f"  closed-loop poles (design model): {np.array2string(np.linalg.eigvals(A_hat), precision=3)}")
    Kss = feedback_lti(ctrl)
    act = ActuatorConfig()
    sp300 = linearize_short_period(DESIGN_SPEED_FPS, DESIGN_ALTITUDE_FT).derivatives
    sp600 = linearize_short_period(600.0, DESIGN_ALTITUDE_FT).derivatives
    actuator = actuator_model(act.wn_rad_s, act.zeta)
    print(f"  at the elevon, design model:          {margins(short_period_plant(sp300), Kss)}")
    print(f"  at the elevon, with the actuator:     "
          f"{margins(control.series(actuator, short_period_plant(sp300)), Kss)}")
    P600 = control.series(actuator, short_period_plant(sp600))
    poles600 = control.poles(control.feedback(P600, Kss, sign=+1))
    print(f"  at 600 ft/s (same gains), actuator:   {margins(P600, Kss)}; "
          f"max closed-loop real part {np.max(poles600.real):.3f} 1/s")
    scipy.io.savemat(OUT_FILE, mats, do_compression=False, oned_as="column")
    print(f"wrote {OUT_FILE.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
