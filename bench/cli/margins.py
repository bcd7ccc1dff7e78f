"""``bench margins SCENARIO``: Bode and Nichols plots of the loop whose margins ``summary.json`` reports
(the flying wing or a mapped JSBSim aircraft, flown by the alpha autopilot).

The loop is :func:`bench.analysis.flight_analysis.baseline_loop` (the same function
``loop_margins`` uses for the run summary): the short-period model of Eq. (41)
linearised at the scenario's flight condition, in series with the linear
actuator, closed by the inversion + PI designed at the design point, broken at
the elevon command, with the scenario's own ``uncertainty.transport_delay_s``.
Units: rad, rad/s; magnitudes in dB, phases in deg.

Registered by :mod:`bench.cli.app` through :func:`register`.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from bench.io.atomic_files import atomic_write, atomic_write_text, strict_json

MARGINS_FILE = "margins.json"
#: Frequency range of the plots, rad/s: below the PI zero, above the actuator.
OMEGA_RANGE_RAD_S = (1e-2, 1e3)
#: Below this loop gain, dB, the phase no longer bears on a margin: the phase axes end there.
PLOTTED_MAGNITUDE_DB = -40.0


def scenario_loop(scenario, source: str | Path = "scenario"):
    """``(L, margins)`` of a validated alpha-autopilot scenario on an aircraft (the flying wing
    or a mapped JSBSim model whose pitch control has a second-order actuator; ``source``
    names it in errors): the loop designed at the design point on the nominal aircraft,
    flown at the flight condition on the true one (:func:`bench.flight.build.flight_condition_derivatives`).

    Raises
    ------
    bench.errors.ScenarioError
        If the scenario is not an aircraft flown by the alpha autopilot, or its pitch control
        has no second-order actuator to put in the loop.
    bench.errors.UntrimmableError
        If its design point or flight condition cannot be trimmed.
    bench.errors.UnflyableScenarioError
        If its loop cannot be designed or analysed (gains that overflow a float), or its
        mapping does not fit the model (a property it lacks, a control that does not move its
        surface one for one).
    """
    from bench.flight.build import aircraft_derivatives, flight_condition_derivatives, mapping_actuator_mode
    from bench.analysis.flight_analysis import baseline_loop, loop_margins
    from bench.errors import ScenarioError
    from bench.flight.experiment import named_as_unflyable
    from bench.config.scenario import AlphaAutopilotConfig
    from bench.sim.plants.flying_wing import flying_wing_mapping
    from controllers.alpha_autopilot import AlphaLoopDesign, PitchRateInversion

    cfg, plant = scenario.controller, scenario.plant
    if not isinstance(cfg, AlphaAutopilotConfig) or plant.type not in ("flying_wing", "jsbsim"):
        raise ScenarioError(f"{source}: bench margins needs controller.type alpha_autopilot on an "
                            f"aircraft (plant.type flying_wing or jsbsim; the scenario has {cfg.type} "
                            f"on {plant.type})")
    mapping = flying_wing_mapping(plant) if plant.type == "flying_wing" else plant
    mode = mapping_actuator_mode(mapping)
    if mode is None:
        raise ScenarioError(f"{source}: plant.controls.{next(iter(mapping.controls))}: bench margins "
                            f"needs a second-order actuator (actuator or model_actuator with wn_rad_s "
                            f"and zeta) in front of the pitch control, to put in the loop")
    flight = (mapping.trim.speed_fps, mapping.trim.altitude_ft)
    with named_as_unflyable(source):    # a trim failure, or gains that overflow the loop
        design_d = aircraft_derivatives(plant, cfg.design_speed_fps, cfg.design_altitude_ft)
        true_d = flight_condition_derivatives(plant, *flight, scenario.uncertainty.input_gain)
        design = AlphaLoopDesign(design_d, cfg.omega_n_rad_s, cfg.zeta)
        inversion = PitchRateInversion(design_d, design.tau_q_s)
        L, _, _ = baseline_loop(true_d, design, inversion, *mode)
        return L, loop_margins(true_d, design, inversion, *mode,
                               transport_delay_s=scenario.uncertainty.transport_delay_s)


def _phase_window(phase_deg, mag_db, ref_deg: float) -> tuple[float, float]:
    """Phase axis limits, deg: the phase where ``|L|`` is above :data:`PLOTTED_MAGNITUDE_DB`
    and the -180-deg reference, so that a delay's phase, falling without bound where the
    loop has no gain left, does not squeeze the crossovers into a line."""
    seen = phase_deg[mag_db >= PLOTTED_MAGNITUDE_DB]
    seen = seen if seen.size else phase_deg
    return min(seen.min(), ref_deg) - 30.0, max(seen.max(), ref_deg) + 30.0


def write_margin_plots(L, margins: dict, out_dir: Path, title: str) -> list[Path]:
    """Bode (with the margins marked) and Nichols plots of the SISO loop ``L`` and the
    transport delay ``margins`` include, taken exactly (``e^(-j w tau)``)."""
    import matplotlib
    matplotlib.use("Agg")
    import control
    import matplotlib.pyplot as plt
    import numpy as np

    omega = np.logspace(*np.log10(OMEGA_RANGE_RAD_S), 2000)
    h = np.squeeze(control.frequency_response(L, omega).complex) \
        * np.exp(-1j * omega * margins.get("transport_delay_s", 0.0))
    mag_db = 20 * np.log10(np.abs(h))
    phase_deg = np.degrees(np.unwrap(np.angle(h)))
    gm, pm = margins["gain_margin_db"], margins["phase_margin_deg"]
    w_gc, w_pc = margins["gain_crossover_rad_s"], margins["phase_crossover_rad_s"]
    head = (f"GM {gm:.1f} dB at {w_pc:.1f} rad/s" if gm is not None else "GM infinite") + ", " + \
           (f"PM {pm:.1f} deg at {w_gc:.1f} rad/s" if pm is not None else "PM infinite")
    if margins.get("transport_delay_s"):
        title += f", with its {1e3 * margins['transport_delay_s']:g}-ms transport delay"

    fig, (ax_m, ax_p) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    ax_m.semilogx(omega, mag_db, color="#1f77b4")
    ax_m.axhline(0, color="k", lw=0.7)
    ax_p.semilogx(omega, phase_deg, color="#1f77b4")
    # phase reference: the -180 deg line (mod 360) nearest the curve at crossover
    ref = -180.0 + 360.0 * np.round((np.interp(w_gc or omega[0], omega, phase_deg) + 180.0) / 360.0)
    ax_p.axhline(ref, color="k", lw=0.7)
    phase_window = _phase_window(phase_deg, mag_db, ref)
    ax_p.set_ylim(*phase_window)
    if w_gc is not None and pm is not None:
        for ax in (ax_m, ax_p):
            ax.axvline(w_gc, color="#2ca02c", ls="--", lw=1)
        ax_p.annotate(f"PM {pm:.1f} deg", (w_gc, ref + pm), xytext=(6, -4), textcoords="offset points",
                      color="#2ca02c", fontsize=9)
    if w_pc is not None and gm is not None:
        for ax in (ax_m, ax_p):
            ax.axvline(w_pc, color="#d62728", ls="--", lw=1)
        ax_m.annotate(f"GM {gm:.1f} dB", (w_pc, -gm), xytext=(6, 0), textcoords="offset points",
                      color="#d62728", fontsize=9)
    ax_m.set_ylabel("|L| [dB]")
    ax_p.set_ylabel("phase of L [deg]")
    ax_p.set_xlabel("frequency [rad/s]")
    for ax in (ax_m, ax_p):
        ax.grid(True, which="both", alpha=0.3)
    ax_m.set_title(f"Loop broken at the elevon command: {head}\n{title}", fontsize=10)
    fig.tight_layout()
    bode = out_dir / "bode.png"
    atomic_write(bode, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7.5, 6.5))
    ax.plot(phase_deg - (ref + 180.0), mag_db, color="#1f77b4")   # critical point at -180 deg
    ax.plot([-180.0], [0.0], "r+", ms=14, mew=2, label="critical point (-180 deg, 0 dB)")
    ax.set_xlim(*(w - (ref + 180.0) for w in phase_window))
    ax.set_ylim(max(mag_db.min(), PLOTTED_MAGNITUDE_DB) - 5.0, mag_db.max() + 5.0)
    ax.set_xlabel("phase of L [deg]")
    ax.set_ylabel("|L| [dB]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.08), fontsize=8, borderaxespad=0.0)
    ax.set_title(f"Nichols: {head}\n{title}", fontsize=10, loc="left")
    fig.tight_layout()
    nichols = out_dir / "nichols.png"
    atomic_write(nichols, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    plt.close(fig)
    return [bode, nichols]


def cmd_margins(args) -> int:
    from bench.config.scenario import load_scenario

    from bench.cli.results import check_result_out

    scenario, _ = load_scenario(args.scenario, args.set or ())   # ScenarioError -> exit status 2
    name = Path(args.scenario).stem
    out = Path(args.out) if args.out else Path("runs") / name / "margins"
    check_result_out(out)
    L, margins = scenario_loop(scenario, args.scenario)
    out.mkdir(parents=True, exist_ok=True)
    written = write_margin_plots(L, margins, out, name)
    path = out / MARGINS_FILE
    atomic_write_text(path, strict_json(margins, indent=2) + "\n")
    from bench.io.log_units import format_quantity, metric_unit
    for key, value in margins.items():     # margins.json keeps full precision
        unit = "1/s" if key.endswith("_per_s") else metric_unit(key, {})
        print(f"  {key:34s} {format_quantity(value, unit)}")
    print(f"wrote {path}, " + ", ".join(str(p) for p in written))
    return 0


def register(subparsers) -> None:
    """Add ``margins`` to an argparse ``add_subparsers()`` object."""
    p = subparsers.add_parser(
        "margins", help="Bode and Nichols plots of the autopilot loop at a scenario's flight condition",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Linearise the scenario's aircraft (the flying wing or a mapped JSBSim model) at its "
                    "flight condition, close the baseline alpha autopilot around it (designed at its "
                    "design point), break the loop at the pitch-control command and write bode.png, "
                    "nichols.png and margins.json (the numbers summary.json reports under "
                    "design.margins).",
        epilog="examples:\n  bench margins flying_wing_600_baseline\n"
               "  bench margins f16_600_baseline\n"
               "  bench margins flying_wing_300_baseline --set controller.omega_n_rad_s=6 --out /tmp/m\n\n"
               "exit status: 0 done, 2 bad scenario (not an aircraft flown by the alpha autopilot, or "
               "no second-order actuator in front of its pitch control)")
    p.add_argument("scenario", help="scenario name or YAML file")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a scenario key")
    p.add_argument("--out", help="output directory (default runs/<scenario>/margins)")
    p.set_defaults(func=cmd_margins)
