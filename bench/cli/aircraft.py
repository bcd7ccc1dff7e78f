"""``bench trim`` and ``bench linearize``: trim and short-period derivatives of the flying wing,
or of any scenario's (or plant fragment's) JSBSim aircraft (``--scenario``).

Registered by :mod:`bench.cli.app` through :func:`register`.
"""

from __future__ import annotations

import argparse
import math
import sys


def _add_condition(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scenario", help="a scenario file or shipped name: its aircraft (the flying wing or "
                                      "a JSBSim mapping) at its own trim condition, which --speed-fps and "
                                      "--altitude-ft then override")
    p.add_argument("--speed-fps", type=float, help="true airspeed, ft/s (required without --scenario)")
    p.add_argument("--altitude-ft", type=float,
                   help="altitude above sea level, ft (required without --scenario)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="with --scenario: override a key of its plant section, e.g. "
                        "plant.aero_scale.cm_delta=0.5 (repeatable)")
    p.add_argument("--json", action="store_true", help="print one JSON object (for scripts)")


def _condition_errors(command: str, exc) -> int:
    """A flight condition the wing's schema refuses (``FlyingWingPlantConfig``: a pydantic
    ``ValidationError``), one line per problem naming the option; exit status 2."""
    for err in exc.errors():
        option = "--" + str(err["loc"][0]).replace("_", "-") if err["loc"] else "the condition"
        print(f"bench {command}: error: {option} {err.get('input')!r}: {err['msg']}", file=sys.stderr)
    return 2


def _source(args: argparse.Namespace) -> str:
    """``"<--scenario>: "`` in front of a trim or mapping error, naming the file whose plant
    section it is (the message names the key); nothing for the wing's own condition."""
    return "" if args.scenario is None else f"{args.scenario}: "


#: The scenario keys of the trim condition, per plant type (flying_wing, a JSBSim mapping)
CONDITION_KEYS = {"flying_wing": ("plant.speed_fps", "plant.altitude_ft"),
                  "jsbsim": ("plant.trim.speed_fps", "plant.trim.altitude_ft")}


#: The scenario keys ``bench trim/linearize --scenario`` reads (so the ones ``--set`` may change).
AIRCRAFT_KEYS = ("plant", "dt_s")


def scenario_aircraft(args: argparse.Namespace):
    """The validated plant section of ``--scenario`` (a scenario or a plant fragment such as
    ``aircraft/f16``) with the ``--set`` overrides and then ``--speed-fps`` / ``--altitude-ft``
    written over its trim condition, and the step to build it at (the file's ``dt_s``, else
    the linearizer's).

    Raises
    ------
    bench.errors.ScenarioError
        For a plant section that does not validate (a value named as the option that gave it)
        or a plant that is not a JSBSim aircraft.
    """
    from bench.config.scenario import load_plant, parse_override
    from bench.errors import ScenarioError
    from bench.sim.linearize import LINEARIZE_DT_S
    overrides = list(args.set or [])
    for o in overrides:
        key = parse_override(o)[0]
        if key[0] not in AIRCRAFT_KEYS:
            raise ScenarioError(f"--set {o}: the trim and the linearisation read only the scenario's "
                                f"{' and '.join(AIRCRAFT_KEYS)}; '{'.'.join(map(str, key))}' would change nothing")
    section, data = load_plant(args.scenario, overrides)
    keys = CONDITION_KEYS.get(section.plant.type)
    if keys is None:
        raise ScenarioError(f"{args.scenario}: plant '{section.plant.type}' is not a JSBSim aircraft "
                            f"({' or '.join(CONDITION_KEYS)}): it has no trim")
    given = [(key, option, value) for key, option, value in
             zip(keys, ("--speed-fps", "--altitude-ft"), (args.speed_fps, args.altitude_ft))
             if value is not None]
    if given:
        section, data = load_plant(args.scenario, overrides, {key: value for key, _, value in given},
                                   {key: f"{option} {value:g}" for key, option, value in given})
    dt_s = data.get("dt_s")
    return section.plant, dt_s if isinstance(dt_s, (int, float)) and dt_s > 0 else LINEARIZE_DT_S


def _flying_wing_condition(args: argparse.Namespace, command: str) -> str | None:
    """Why the options do not give the flying wing a condition (None when they do)."""
    missing = [o for o, v in (("--speed-fps", args.speed_fps), ("--altitude-ft", args.altitude_ft)) if v is None]
    return (f"bench {command}: error: {' and '.join(missing)} required (or --scenario, whose aircraft "
            f"and trim condition are then used)") if missing else None


def _trim(args: argparse.Namespace) -> int:
    from pydantic import ValidationError
    from bench.errors import JSBSimMappingError, TrimError
    from bench.sim.linearize import LINEARIZE_DT_S

    try:
        if args.set and args.scenario is None:
            print("bench trim: error: --set needs --scenario (the keys are a scenario's)", file=sys.stderr)
            return 2
        if args.scenario is not None:
            from bench.flight.build import build_plant
            from bench.sim.linearize import linearize
            plant = build_plant(*scenario_aircraft(args))
            # the mapping's controls checked as the linearizer checks them (each moves its surface,
            # one for one): a newcomer checks a mapping with trim first (docs/jsbsim_aircraft.md)
            linearize(getattr(plant, "inner", plant))
        elif (problem := _flying_wing_condition(args, "trim")) is not None:
            print(problem, file=sys.stderr)
            return 2
        else:
            from bench.sim.plants.flying_wing import flying_wing_plant
            plant = flying_wing_plant(LINEARIZE_DT_S, args.speed_fps, args.altitude_ft)
    except ValidationError as exc:
        return _condition_errors("trim", exc)
    except (TrimError, JSBSimMappingError) as exc:    # the aircraft cannot be trimmed or linearised
        print(f"bench trim: error: {_source(args)}{exc}", file=sys.stderr)
        return 2
    info = plant.info()
    if args.json:
        from bench.io.atomic_files import strict_json
        print(strict_json(info, indent=2))
        return 0
    print_trim(info)
    return 0


def print_trim(info: dict, stream=None) -> None:
    """A trimmed JSBSim plant's ``info()`` as a few lines: condition, alpha, each control
    (in degrees too when its unit is rad), throttle and thrust, the residual accelerations."""
    stream = stream or sys.stdout
    name = "Flying wing" if info["aircraft"] == "flying_wing" else info["aircraft"]
    r = info["trim_residuals"]
    print(f"{name} trimmed at V = {info['speed_fps']:g} ft/s, h = {info['altitude_ft']:g} ft "
          f"(Mach {info['mach']:.3f}, qbar {info['qbar_psf']:.1f} psf)", file=stream)
    print(f"  {'alpha':<10} {info['alpha_trim_deg']:8.3f} deg   (theta {info['theta_trim_deg']:.3f} deg)",
          file=stream)
    for control, trim in info["controls_trim"].items():
        value, unit = trim["value"], trim["unit"]
        text = (f"{math.degrees(value):8.3f} deg   ({value:.5f} rad)" if unit == "rad"
                else f"{value:8.4g} {unit}")
        print(f"  {control:<10} {text}", file=stream)
    print(f"  {'throttle':<10} {info['throttle_trim']:8.4f}       (thrust {info['thrust_trim_lbs']:.0f} lb)",
          file=stream)
    print(f"  residuals  udot {r['udot_ft_s2']:.2e} ft/s^2, wdot {r['wdot_ft_s2']:.2e} ft/s^2, "
          f"qdot {r['qdot_rad_s2']:.2e} rad/s^2", file=stream)


def _linearize(args: argparse.Namespace) -> int:
    from pydantic import ValidationError
    from bench.sim.linearize import ShortPeriodModel, linearize_at, linearize_short_period
    from bench.sim.plants.flying_wing import flying_wing_mapping
    from bench.errors import JSBSimMappingError, TrimError

    try:
        if args.set and args.scenario is None:
            print("bench linearize: error: --set needs --scenario (the keys are a scenario's)",
                  file=sys.stderr)
            return 2
        if args.scenario is not None:
            plant_cfg, _ = scenario_aircraft(args)
            if plant_cfg.type != "flying_wing":
                return _mapped_linearization(args, linearize_at(plant_cfg))
            m = ShortPeriodModel.of(linearize_at(flying_wing_mapping(plant_cfg)))  # its aero_scale too
        elif (problem := _flying_wing_condition(args, "linearize")) is not None:
            print(problem, file=sys.stderr)
            return 2
        else:
            m = linearize_short_period(args.speed_fps, args.altitude_ft)
    except ValidationError as exc:
        return _condition_errors("linearize", exc)
    except (TrimError, JSBSimMappingError) as exc:    # the aircraft cannot be trimmed or linearised
        print(f"bench linearize: error: {_source(args)}{exc}", file=sys.stderr)
        return 2
    if args.json:
        from bench.io.atomic_files import strict_json
        print(strict_json(m.as_dict(), indent=2))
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
    _print_derivatives(m.derivatives)
    return 0


def derivative_rows(d) -> list[tuple[str, float, str]]:
    """``(label, value, unit)`` of the Eq. (41) derivatives of ``d``
    (:class:`controllers.alpha_autopilot.ShortPeriodDerivatives`), the constants of
    Eqs. (42)-(44) and the short-period mode."""
    return [("Z_alpha/U0", d.z_alpha_over_u0_per_s, "1/s"), ("M_alpha", d.m_alpha_per_s2, "1/s^2"),
            ("M_q", d.m_q_per_s, "1/s"), ("Z_delta/U0", d.z_delta_over_u0_per_s, "1/s"),
            ("M_delta", d.m_delta_per_s2, "1/s^2"),
            ("k_alpha", d.k_alpha, "1/s"), ("a_alpha", d.a_alpha, "1/s"),
            ("k_q", d.k_q, "1/s^2"), ("a_q", d.a_q, "1/s"),
            ("k_alpha a_alpha / k_q", d.k_alpha_a_alpha / d.k_q, "1/s"),
            ("short-period wn", d.short_period_wn_rad_s, "rad/s"),
            ("short-period zeta", d.short_period_zeta, "-")]


def _print_derivatives(d) -> None:
    for label, value, unit in derivative_rows(d):
        print(f"  {label:22s} {value:12.5f} {unit}")
    c1, c0 = d.characteristic
    if not c0 > 0:      # wn and zeta are NaN: say what the mode is instead
        disc = math.sqrt(c1 * c1 - 4.0 * c0)
        roots = ((-c1 - disc) / 2.0, (-c1 + disc) / 2.0)
        what = ("; a divergence, statically unstable: M_alpha above Z_alpha/U0 M_q" if roots[1] > 0
                else "")
        print(f"  {'short-period roots':22s} {roots[0]:+.5f}, {roots[1]:+.5f} 1/s (real: no wn or zeta{what})")


def _mapped_linearization(args: argparse.Namespace, model) -> int:
    """``bench linearize --scenario`` of a mapped JSBSim aircraft: its Eq. (41) derivatives per
    controller unit of its first control, and (``--json``, ``--python``) its full
    longitudinal model."""
    d = model.short_period_derivatives()
    t, control = model.trim, model.control_names[0]
    if args.json:
        from bench.io.atomic_files import strict_json
        print(strict_json({"aircraft": t.get("aircraft"), "speed_fps": t["speed_fps"],
                           "altitude_ft": t["altitude_ft"], "control": control,
                           **{label: value for label, value, _ in derivative_rows(d)},
                           "longitudinal": model.as_dict()}, indent=2))
        return 0
    if args.python:
        import numpy as np
        with np.printoptions(precision=6, suppress=False):
            print(model.state_space())
        print("\n# in Python: bench.sim.linearize.linearize_at(scenario.plant).state_space()")
        return 0
    unit = t["controls_trim"][control]["unit"]
    print(f"Short-period model (Eq. 41) of {t.get('aircraft')} at V = {t['speed_fps']:g} ft/s, "
          f"h = {t['altitude_ft']:g} ft (Mach {t['mach']:.3f}, qbar {t['qbar_psf']:.1f} psf), "
          f"per {unit} of {control}")
    controls = ", ".join(f"{name} {c['value']:.5g} {c['unit']}" for name, c in t["controls_trim"].items())
    print(f"  trim: alpha {math.degrees(t['alpha_trim_rad']):.3f} deg, {controls}, "
          f"throttle {t['throttle_trim']:.4f}")
    _print_derivatives(d)
    return 0


def register(subparsers) -> None:
    """Add ``trim`` and ``linearize`` to an argparse ``add_subparsers()`` object."""
    p = subparsers.add_parser(
        "trim", help="trim the flying wing (or a scenario's aircraft) in level flight",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Trim the JSBSim flying wing, or the aircraft of a scenario or plant fragment "
                    "(--scenario), in wings-level, level flight and print alpha, the controls, "
                    "throttle and the residual accelerations.",
        epilog="examples:\n  bench trim --speed-fps 300 --altitude-ft 5000\n"
               "  bench trim --speed-fps 600 --altitude-ft 5000 --json\n"
               "  bench trim --scenario aircraft/f16 --speed-fps 450   "
               "a mapping's trim before any scenario flies it\n\n"
               "exit status: 0 trimmed, 2 the condition cannot be trimmed or the input is bad")
    _add_condition(p)
    p.set_defaults(func=_trim)
    p = subparsers.add_parser(
        "linearize", help="short-period derivatives (Eq. 41) at a trim point",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Trim the flying wing, or the aircraft of a scenario or plant fragment "
                    "(--scenario), and print the short-period derivatives of Eq. (41), the "
                    "transfer-function constants of Eqs. (42)-(44) and the short-period mode "
                    "(surface position as input: the actuator is excluded; a mapped aircraft's "
                    "per controller unit of its first control).",
        epilog="examples:\n  bench linearize --speed-fps 300 --altitude-ft 5000\n"
               "  bench linearize --speed-fps 600 --altitude-ft 5000 --json > lin600.json\n"
               "  bench linearize --scenario f16_600_baseline    the F-16 at its scenario's trim\n\n"
               "exit status: 0 done, 2 the condition cannot be trimmed or the input is bad")
    _add_condition(p)
    p.add_argument("--python", action="store_true",
                   help="print the model as a python-control StateSpace (bench.sim.linearize.state_space)")
    p.set_defaults(func=_linearize)
