"""``bench trim`` and ``bench linearize``: the flying wing's trim and short-period derivatives.

Registered by :mod:`bench.cli.app` through :func:`register`.
"""

from __future__ import annotations

import argparse
import json
import math
import sys


def _add_condition(p: argparse.ArgumentParser) -> None:
    p.add_argument("--speed-fps", type=float, required=True, help="true airspeed, ft/s")
    p.add_argument("--altitude-ft", type=float, required=True, help="altitude above sea level, ft")
    p.add_argument("--json", action="store_true", help="print one JSON object (for scripts)")


def _condition_errors(command: str, exc) -> int:
    """A flight condition the wing's schema refuses (``FlyingWingPlantConfig``: a pydantic
    ``ValidationError``), one line per problem naming the option; exit status 2."""
    for err in exc.errors():
        option = "--" + str(err["loc"][0]).replace("_", "-") if err["loc"] else "the condition"
        print(f"bench {command}: error: {option} {err.get('input')!r}: {err['msg']}", file=sys.stderr)
    return 2


def _trim(args: argparse.Namespace) -> int:
    from pydantic import ValidationError
    from bench.errors import TrimError
    from bench.sim.plants.flying_wing import flying_wing_plant
    from bench.sim.linearize import LINEARIZE_DT_S

    try:
        plant = flying_wing_plant(LINEARIZE_DT_S, args.speed_fps, args.altitude_ft)
    except ValidationError as exc:
        return _condition_errors("trim", exc)
    except TrimError as exc:
        print(f"bench trim: {exc}", file=sys.stderr)
        return 2
    info = plant.info()
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    r = info["trim_residuals"]
    print(f"Flying wing trimmed at V = {info['speed_fps']:g} ft/s, h = {info['altitude_ft']:g} ft "
          f"(Mach {info['mach']:.3f}, qbar {info['qbar_psf']:.1f} psf)")
    print(f"  alpha      {info['alpha_trim_deg']:8.3f} deg   (theta {info['theta_trim_deg']:.3f} deg)")
    elevon_deg = math.degrees(info["controls_trim"]["elevon"]["value"])
    print(f"  elevon     {elevon_deg:8.3f} deg   (+ = trailing edge down)")
    print(f"  throttle   {info['throttle_trim']:8.4f}       (thrust {info['thrust_trim_lbs']:.0f} lb)")
    print(f"  residuals  udot {r['udot_ft_s2']:.2e} ft/s^2, wdot {r['wdot_ft_s2']:.2e} ft/s^2, "
          f"qdot {r['qdot_rad_s2']:.2e} rad/s^2")
    return 0


def _linearize(args: argparse.Namespace) -> int:
    from pydantic import ValidationError
    from bench.sim.linearize import linearize_short_period
    from bench.errors import TrimError

    try:
        m = linearize_short_period(args.speed_fps, args.altitude_ft)
    except ValidationError as exc:
        return _condition_errors("linearize", exc)
    except TrimError as exc:
        print(f"bench linearize: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(m.as_dict(), indent=2))
        return 0
    if args.python:
        import numpy as np
        with np.printoptions(precision=6, suppress=False):
            print(m.state_space("short_period"))
        print(f"\n# in Python: bench.sim.linearize.state_space({m.speed_fps:g}, {m.altitude_ft:g}) "
              f"(which='longitudinal' for [V, alpha, q, theta, h])")
        return 0
    print(f"Short-period model (Eq. 41) at V = {m.speed_fps:g} ft/s, h = {m.altitude_ft:g} ft "
          f"(Mach {m.mach:.3f}, qbar {m.qbar_psf:.1f} psf)")
    print(f"  trim: alpha {math.degrees(m.alpha_trim_rad):.3f} deg, elevon "
          f"{math.degrees(m.elevon_trim_rad):.3f} deg, throttle {m.throttle_trim:.4f}")
    for label, value, unit in (("Z_alpha/U0", m.z_alpha_over_u0_per_s, "1/s"),
                               ("M_alpha", m.m_alpha_per_s2, "1/s^2"), ("M_q", m.m_q_per_s, "1/s"),
                               ("Z_delta/U0", m.z_delta_over_u0_per_s, "1/s"),
                               ("M_delta", m.m_delta_per_s2, "1/s^2"),
                               ("k_alpha", m.k_alpha, "1/s"), ("a_alpha", m.a_alpha, "1/s"),
                               ("k_q", m.k_q, "1/s^2"), ("a_q", m.a_q, "1/s"),
                               ("k_alpha a_alpha / k_q", m.g_alpha_q_gain, "1/s"),
                               ("short-period wn", m.short_period_wn_rad_s, "rad/s"),
                               ("short-period zeta", m.short_period_zeta, "-")):
        print(f"  {label:22s} {value:12.5f} {unit}")
    return 0


def register(subparsers) -> None:
    """Add ``trim`` and ``linearize`` to an argparse ``add_subparsers()`` object."""
    p = subparsers.add_parser(
        "trim", help="trim the flying wing in level flight",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Trim the JSBSim flying wing in wings-level, level flight and print alpha, "
                    "elevon, throttle and the residual accelerations.",
        epilog="example:\n  bench trim --speed-fps 300 --altitude-ft 5000\n"
               "  bench trim --speed-fps 600 --altitude-ft 5000 --json\n\n"
               "exit status: 0 trimmed, 2 the condition cannot be trimmed")
    _add_condition(p)
    p.set_defaults(func=_trim)
    p = subparsers.add_parser(
        "linearize", help="short-period derivatives (Eq. 41) at a trim point",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Trim the flying wing and print the short-period derivatives of Eq. (41), "
                    "the transfer-function constants of Eqs. (42)-(44) and the short-period mode "
                    "(elevon position as input: the actuator is excluded).",
        epilog="example:\n  bench linearize --speed-fps 300 --altitude-ft 5000\n"
               "  bench linearize --speed-fps 600 --altitude-ft 5000 --json > lin600.json\n\n"
               "exit status: 0 done, 2 the condition cannot be trimmed")
    _add_condition(p)
    p.add_argument("--python", action="store_true",
                   help="print the model as a python-control StateSpace (bench.sim.linearize.state_space)")
    p.set_defaults(func=_linearize)
