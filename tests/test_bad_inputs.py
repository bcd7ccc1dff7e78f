"""A catalogue of bad inputs and faults: each ends in one message, its exit status, no traceback,
and no output directory (nor a temporary one beside it).

Every entry is ``(id, argv, expected exit status, fragment the message must contain)``.  The
argv may use ``{d}`` (the test's directory, holding the files of :data:`FILES`), ``{run}`` (a
finished run), ``{out}`` (a fresh output path that must not exist afterwards).  Run in-process
through :func:`bench.cli.main` (no subprocess: imports are paid once).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from bench.cli import main

SIMPLE = "extends: simple_augmented\nduration_s: 1\n"
FLIGHT = "extends: flying_wing_300_baseline\nduration_s: 1\n"

#: file name -> contents (str: UTF-8 text; bytes: written as is)
FILES: dict[str, str | bytes] = {
    "binary.yaml": b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR",
    "latin1.yaml": "description: caf\xe9\nextends: simple_augmented\n".encode("latin-1"),
    "list.yaml": "- 1\n- 2\n",
    "badyaml.yaml": "plant: {type: simple_true\n",
    "unknown_key.yaml": SIMPLE + "nn: {gama1: 5}\n",
    "nan_amplitude.yaml": SIMPLE + "command: {amplitude: .nan}\n",
    "inf_gamma.yaml": SIMPLE + "nn: {gamma1: .inf}\n",
    "nan_input_scale.yaml": SIMPLE + "nn: {input_scale: {z: .nan}}\n",
    "nan_tuple.yaml": SIMPLE + "nn: {q_diag: [1, .nan, 1]}\n",
    "inf_duration.yaml": SIMPLE.replace("duration_s: 1", "duration_s: .inf"),
    "huge_duration.yaml": SIMPLE.replace("duration_s: 1", "duration_s: 1.0e+12"),
    "tiny_dt.yaml": SIMPLE + "dt_s: 1.0e-12\n",
    "huge_neurons.yaml": SIMPLE + "nn: {hidden_neurons: 100000000}\n",
    "fast_square.yaml": SIMPLE.replace("duration_s: 1", "duration_s: 100") + "command: {period_s: 0.01, rise_time_s: 0.001}\n",
    "many_doublets.yaml": "extends: flying_wing_300_baseline\ncommand: {count: 100000000}\n",
    "alpha_inverted.yaml": FLIGHT + "plant: {departure: {alpha_min_deg: 10, alpha_max_deg: 5}}\n",
    "mismatch.yaml": ("plant: {type: flying_wing, speed_fps: 300, altitude_ft: 5000}\n"
                      "controller: {type: simple_pi_state_feedback}\n"
                      "command: {type: square_wave, amplitude: 1}\nduration_s: 1\ndt_s: 0.01\n"),
    "negative_seed.yaml": SIMPLE + "nn: {seed: -1}\n",
    "failures_mapping.yaml": FLIGHT + "failures: {type: cg_shift, aft_in: 2, start_s: 0.5}\n",
    "negative_q.yaml": SIMPLE + "nn: {q_diag: [1, -1, 1]}\n",
    "extends_missing.yaml": "extends: no_such_scenario\n",
    "cycle_a.yaml": "extends: cycle_b.yaml\n",
    "cycle_b.yaml": "extends: cycle_a.yaml\n",
    "extends_number.yaml": "extends: 5\n",
    "extends_sweep.yaml": "extends: sweeps/simple_gains\nduration_s: 1\n",
    "extends_failure_set.yaml": "extends: failures/failures_600\nduration_s: 1\n",
    "kind_sweep.yaml": "base: {baseline: simple_baseline}\nset: {duration_s: 1}\ngrid: {nn.k_z: [1]}\n",
    "flight_untrimmable.yaml": "extends: flying_wing_300_baseline\nduration_s: 1\nplant: {speed_fps: 40}\n",
    "sweep_binary.yaml": b"\x00\x01\x02base: simple_augmented",
    "sweep_latin1.yaml": "description: \xe9\nbase: simple_augmented\ngrid: {nn.k_z: [1]}\n".encode("latin-1"),
    "sweep_nan.yaml": "base: simple_augmented\ngrid: {nn.k_z: [1, .nan]}\n",
    "sweep_nan_set.yaml": "base: simple_augmented\nset: {nn.gamma1: .inf}\ngrid: {nn.k_z: [1]}\n",
    "sweep_nan_range.yaml": "base: simple_augmented\nrandom: {samples: 2, ranges: {nn.k_z: [1, .inf]}}\n",
    "sweep_too_many.yaml": "base: simple_augmented\nrandom: {samples: 10000000, ranges: {nn.k_z: [1, 2]}}\n",
    "sweep_unknown_key.yaml": "base: simple_augmented\ngrid: {nn.gama1: [1]}\n",
    "sweep_two_sources.yaml": "base: simple_augmented\ngrid: {nn.k_z: [1]}\ncases: [{nn.k_z: 1}]\n",
    "sweep_range_below_zero.yaml": "base: simple_augmented\nrandom: {samples: 4, ranges: {nn.gamma1: [-5, 5]}}\n",
    "sweep_range_boolean.yaml": "base: simple_augmented\nrandom: {samples: 4, ranges: {nn.enabled: [0, 1]}}\n",
    "sweep_range_overflow.yaml": "base: simple_augmented\nrandom: {samples: 2, ranges: {nn.k_z: [-1.0e+308, 1.0e+308]}}\n",
    "sweep_fragment.yaml": "base: aircraft/a4\ngrid: {plant.speed_fps: [300]}\n",
    "sweep_base_number.yaml": "base: 5\ngrid: {nn.k_z: [1]}\n",
    "sweep_base_directory.yaml": "base: sweeps\ngrid: {nn.k_z: [1]}\n",
    "sweep_step_tiny.yaml": "base: simple_augmented\nrandom: {samples: 2, ranges: {nn.k_z: [1, 2]}, step: {nn.k_z: 1.0e-320}}\n",
    "sweep_step_huge.yaml": "base: simple_augmented\nrandom: {samples: 2, ranges: {nn.k_z: [1, 2]}, step: {nn.k_z: 1.0e+300}}\n",
    "sweep_range_wide.yaml": ("base: simple_augmented\nrandom: {samples: 2, ranges: {nn.hidden_neurons: [1, 1.0e+300]}, "
                              "integer: [nn.hidden_neurons]}\n"),
    "sweep_ok.yaml": "base: simple_augmented\nset: {duration_s: 1}\ngrid: {nn.k_z: [1]}\n",
    "tab_indent.yaml": "extends: simple_augmented\nnn:\n\tgamma1: 5\n",
    "two_documents.yaml": SIMPLE + "---\nduration_s: 5\n",
    "binary_tag.yaml": SIMPLE + "description: !!binary aGVsbG8=\n",
    "set_tag.yaml": SIMPLE + "controller: {k_state: !!set {8: null, 4: null}}\n",
    "empty.yaml": "# nothing yet\n",
    "typo_mapping.yaml": "extends: aircraft/f16\nplant: {states: {alpha_rad: {property: aero/alpha-radd}}}\n",
    "slow_mapping.yaml": "extends: aircraft/f16\nplant: {trim: {speed_fps: 40}}\n",
    "a_file": "not a directory\n",
    "not_a_log.parquet": b"",   # replaced by a real Parquet file without bench metadata
}

CATALOGUE: list[tuple[str, list[str], int, str]] = [
    # usage and files
    ("no scenario file", ["run", "{d}/absent.yaml", "--out", "{out}"], 2, "no such scenario file"),
    ("scenario is a directory", ["run", "{d}", "--out", "{out}"], 2, "is a directory"),
    ("binary scenario", ["run", "{d}/binary.yaml", "--out", "{out}"], 2, "binary file"),
    ("latin-1 scenario", ["run", "{d}/latin1.yaml", "--out", "{out}"], 2, "not UTF-8"),
    # five lines, one per missing key
    ("an empty scenario", ["run", "{d}/empty.yaml", "--out", "{out}"], 2,
     "empty.yaml: no keys (an empty file, comments only, or extends of empty files): a scenario gives plant, "
     "controller, command, duration_s, dt_s, or extends one that does"),
    ("scenario is a list", ["run", "{d}/list.yaml", "--out", "{out}"], 2, "expected a mapping"),
    ("invalid YAML", ["run", "{d}/badyaml.yaml", "--out", "{out}"], 2, "not valid YAML"),
    # PyYAML's own text spans four lines; one line says where and what
    ("invalid YAML in one line", ["run", "{d}/badyaml.yaml", "--out", "{out}"], 2,
     "badyaml.yaml: not valid YAML: line 2, column 1: did not find expected ',' or '}' (while parsing a "
     "flow mapping begun at line 1, column 8)"),
    ("a tab as indentation", ["run", "{d}/tab_indent.yaml", "--out", "{out}"], 2,
     "tab_indent.yaml: not valid YAML: line 3, column 1: found character that cannot start any token "
     "(a tab: YAML indents with spaces only)"),
    # flown, then a TypeError traceback writing the log's metadata (bytes, a set: no JSON)
    ("a !!binary description", ["run", "{d}/binary_tag.yaml", "--out", "{out}"], 2,
     "binary_tag.yaml: not valid YAML: line 3, column 14: a YAML !!binary value; a bench file holds numbers, "
     "text, true/false, lists and mappings only"),
    ("a !!set of gains", ["run", "{d}/set_tag.yaml", "--out", "{out}"], 2, "a YAML !!set value"),
    ("two YAML documents", ["run", "{d}/two_documents.yaml", "--out", "{out}"], 2,
     "two_documents.yaml: not valid YAML: line 3, column 1: a second YAML document (after '---')"),
    ("unknown key", ["run", "{d}/unknown_key.yaml", "--out", "{out}"], 2, "nn.gama1"),
    ("extends a missing name", ["run", "{d}/extends_missing.yaml", "--out", "{out}"], 2, "no_such_scenario"),
    ("extends cycle", ["run", "{d}/cycle_a.yaml", "--out", "{out}"], 2, "cycle"),
    # named for what it is, not as six missing and unknown keys of the merged mapping
    ("extends a sweep file", ["run", "{d}/extends_sweep.yaml", "--out", "{out}"], 2,
     "extends_sweep.yaml: key 'extends': "),
    ("extends a sweep file, named", ["run", "{d}/extends_sweep.yaml", "--out", "{out}"], 2,
     "simple_gains.yaml: this is a sweep file (run it with bench sweep), not a scenario"),
    ("extends a failure set", ["run", "{d}/extends_failure_set.yaml", "--out", "{out}"], 2,
     "failures_600.yaml: this is a failure-set file (give it to bench evaluate --failures), not a scenario"),
    ("extends a number", ["run", "{d}/extends_number.yaml", "--out", "{out}"], 2, "'extends'"),
    # NaN / inf
    ("NaN amplitude", ["run", "{d}/nan_amplitude.yaml", "--out", "{out}"], 2, "command.amplitude"),
    ("inf gamma1", ["run", "{d}/inf_gamma.yaml", "--out", "{out}"], 2, "nn.gamma1"),
    ("NaN input scale", ["run", "{d}/nan_input_scale.yaml", "--out", "{out}"], 2, "nn.input_scale.z"),
    ("NaN in q_diag", ["run", "{d}/nan_tuple.yaml", "--out", "{out}"], 2, "nn.q_diag"),
    # inf and nan are no YAML numbers (.inf, .nan are): their text is no number to unquote
    ("inf unquoted by --set", ["run", "simple_augmented", "--set", "nn.gamma1=inf", "--out", "{out}"], 2,
     "key 'nn.gamma1': Input should be a valid number (got 'inf', a text: the bench takes finite numbers only)"),
    ("NaN gain by --set", ["run", "simple_augmented", "--set", "controller.k_p=.nan", "--out", "{out}"], 2,
     "controller.k_p"),
    ("inf duration", ["run", "{d}/inf_duration.yaml", "--out", "{out}"], 2, "duration_s"),
    ("failures not a list", ["run", "{d}/failures_mapping.yaml", "--out", "{out}"], 2,
     "key 'failures': expected a list (one '- ' item per entry) (got a mapping)"),
    # bounds and consistency
    ("1e12 s duration", ["run", "{d}/huge_duration.yaml", "--out", "{out}"], 2, "MAX_STEPS"),
    ("1e-12 s step", ["run", "{d}/tiny_dt.yaml", "--out", "{out}"], 2, "MAX_STEPS"),
    ("1e8 neurons", ["run", "{d}/huge_neurons.yaml", "--out", "{out}"], 2, "nn.hidden_neurons"),
    ("fast square wave", ["run", "{d}/fast_square.yaml", "--out", "{out}"], 2, "transitions"),
    ("1e8 doublets", ["run", "{d}/many_doublets.yaml", "--out", "{out}"], 2, "command.count"),
    ("alpha limits inverted", ["run", "{d}/alpha_inverted.yaml", "--out", "{out}"], 2, "alpha_max_deg"),
    ("plant/controller mismatch", ["run", "{d}/mismatch.yaml", "--out", "{out}"], 2, "cannot fly plant"),
    ("negative seed", ["run", "{d}/negative_seed.yaml", "--out", "{out}"], 2, "nn.seed"),
    ("negative q_diag", ["run", "{d}/negative_q.yaml", "--out", "{out}"], 2, "q_diag"),
    # wn dt_s 2.5: the wing's Heun-stepped actuator limit-cycles on its rate limit in level flight
    ("wing step beyond its actuator", ["run", "flying_wing_600_baseline", "--set", "dt_s=0.05",
                                       "--out", "{out}"], 2, "stable below dt_s = 0.0436 s"),
    # ramps longer than the time between transitions: the command never reaches its level
    ("square-wave ramp over half its period", ["run", "simple_augmented", "--set", "command.rise_time_s=30",
                                               "--out", "{out}"], 2, "(with --set command.rise_time_s=30"),
    ("doublet ramp over its hold", ["run", "flying_wing_600_baseline", "--set", "command.rise_time_s=10",
                                    "--set", "command.hold_s=1", "--out", "{out}"], 2,
     "rise_time_s = 10 s is longer than the 1 s between transitions (hold_s)"),
    ("a misspelt section by --set", ["run", "simple_augmented", "--set", "NN.gamma1=5", "--out", "{out}"], 2,
     "key 'NN': unknown key (with --set NN.gamma1=5"),
    ("gust without a direction", ["run", "flying_wing_600_baseline", "--set", "uncertainty.gust.magnitude_fps=20",
                                  "--set", "uncertainty.gust.direction=[0,0,0]", "--out", "{out}"], 2,
     "uncertainty.gust.direction=[0,0,0] (command line): key 'uncertainty.gust.direction': [0, 0, 0] is no direction"),
    # at or above pi / dt_s a sampled command is an alias (a sine at 2 pi / dt_s is sampled as 0)
    ("sine above the Nyquist frequency", ["run", "flying_wing_600_augmented", "--set",
                                          "command={{type: sine, amplitude: 0.02, frequency_rad_s: 2513.27}}",
                                          "--out", "{out}"], 2,
     "command.frequency_rad_s = 2513.27 rad/s is at or above the Nyquist frequency"),
    ("square wave faster than the step", ["run", "simple_augmented", "--set", "command.period_s=0.0015",
                                          "--set", "command.rise_time_s=0.0005", "--out", "{out}"], 2,
     "changes level more than once a step (dt_s = 0.001 s)"),
    ("delay beyond the run", ["run", "simple_baseline", "--set", "duration_s=2",
                              "--set", "uncertainty.transport_delay_s=5", "--out", "{out}"], 2,
     "no command would reach the plant"),
    ("an output of zero weights", ["run", "f16_600_baseline", "--set", "plant.outputs.alpha.of={{alpha_rad: 0.0}}",
                                   "--out", "{out}"], 2, "plant.outputs.alpha.of"),
    ("trim --set outside the aircraft", ["trim", "--scenario", "f16_600_baseline", "--set", "nn.gama1=5"], 2,
     "'nn.gama1' would change nothing"),
    ("linearize --set outside the aircraft", ["linearize", "--scenario", "f16_600_baseline", "--set",
                                              "controller.omega_n_rad_s=-3"], 2, "would change nothing"),
    # tau_q = 1/(2 zeta omega_n) was 0: a ZeroDivisionError traceback in the design
    ("alpha-loop damping of 1e308", ["run", "flying_wing_600_baseline", "--set", "controller.zeta=1e308",
                                     "--out", "{out}"], 2,
     "key 'controller': omega_n_rad_s = 3 rad/s and zeta = 1e+308 make the q loop's time constant "
     "tau_q = 1/(2 zeta omega_n) = 0 s, no finite time"),
    # (1/tau_q)^2 underflowed to 0: "cannot be flown: LinAlgError: Singular matrix" in Eq. (25)
    ("alpha-loop frequency of 1e-200", ["run", "flying_wing_600_baseline", "--set",
                                        "controller.omega_n_rad_s=1e-200", "--out", "{out}"], 2,
     "key 'controller': omega_n_rad_s = 1e-200 rad/s and zeta = 0.7 make the q loop's bandwidth "
     "1/tau_q = 2 zeta omega_n = 1.4e-200 rad/s, whose square"),
    # (h F)^2 overflowed in the step check: "dt_s: Array must not contain infs or NaNs"
    ("elevon actuator of 1e150 rad/s", ["run", "flying_wing_600_baseline", "--set",
                                        "plant.actuator.wn_rad_s=1e150", "--out", "{out}"], 2,
     "key 'dt_s': 0.0025 s is too long a step for the wing's elevon actuator (plant.actuator.wn_rad_s 1e+150, "
     "zeta 0.7): the aircraft steps it with explicit Heun, which diverges at wn dt_s = 2.5e+147; it is stable "
     "below dt_s = 2.18e-150 s"),
    # wn^2 overflowed: an OverflowError traceback from the step check, or from the loop analysis
    # SciPy's "Initial time must be nonnegative" from the filter's discretisation
    ("an L1 filter of no finite time constant", ["run", "simple_l1", "--set", "l1.filter.bandwidth_rad_s=1e-320",
                                                 "--out", "{out}"], 2,
     "key 'l1.filter.bandwidth_rad_s': 9.99989e-321 rad/s makes the filter's time constant 1/w_c no finite time"),
    ("elevon actuator of 1e308 rad/s", ["run", "flying_wing_600_baseline", "--set",
                                        "plant.actuator.wn_rad_s=1e308", "--out", "{out}"], 2,
     "key 'plant.actuator': wn_rad_s = 1e+308 rad/s, zeta = 0.7: the actuator's s^2 + 2 zeta wn s + wn^2 has "
     "coefficients 1.4e+308 and inf, beyond double precision"),
    ("mapped actuator of 1e308 rad/s", ["run", "f16_600_baseline", "--set",
                                        "plant.controls.elevator.actuator.wn_rad_s=1e308", "--out", "{out}"], 2,
     "key 'plant.controls.elevator.actuator.second_order': wn_rad_s = 1e+308 rad/s, zeta = 0.7: the "
     "actuator's s^2 + 2 zeta wn s + wn^2 has coefficients"),
    # numpy's "high - low range exceeds valid bounds" traceback while drawing the weights
    ("initial weights of scale 1e308", ["run", "simple_augmented", "--set", "nn.w1_init_scale=1e308",
                                        "--out", "{out}"], 2,
     "key 'nn.w1_init_scale': the weights are drawn from U(-scale, scale), whose width 2 x scale overflows"),
    # 2 w^2 was 0: a ZeroDivisionError traceback from the compiled step
    ("RBF width of 1e-320", ["run", "simple_mrac", "--set",
                             "mrac.regressor={{type: rbf, centres: [[1, 1, 1]], width: 1.0e-320}}", "--out", "{out}"],
     2, "width': too small to compute with: 2 w^2, the denominator of each basis function, is 0"),
    ("a PI gain that overflows the design loop", ["run", "simple_baseline", "--set", "controller.k_p=1e308",
                                                  "--out", "{out}"], 2,
     "simple_baseline.yaml: cannot be flown: the design closed loop A_hat, B_hat of Eq. (11) overflows"),
    # omega_n 1e150: numpy's "Array must not contain infs or NaNs" from the design
    ("alpha loop faster than the step", ["run", "flying_wing_600_baseline", "--set",
                                         "controller.omega_n_rad_s=1e150", "--out", "{out}"], 2,
     "controller: the q loop's bandwidth 1/tau_q = 2 zeta omega_n = 1.4e+150 rad/s (omega_n_rad_s 1e+150, "
     "zeta 0.7) is at or above the Nyquist frequency pi / dt_s = 1257 rad/s"),
    # "Input should be less than 1": a whole loss is a surface that no longer moves
    ("a whole effectiveness loss", ["run", "flying_wing_600_baseline", "--set",
                                    "failures=[{{type: effectiveness_loss, fraction: 1, start_s: 5}}]",
                                    "--out", "{out}"], 2,
     "fraction': 1 leaves the control no effect; a loss is a fraction in [0, 1). For a surface that no "
     "longer moves, fly type surface_stuck"),
    ("simple PI without integral gain", ["run", "simple_baseline", "--set", "controller.k_i=0", "--out", "{out}"],
     2, "key 'controller.k_i': must not be 0"),
    ("departure bound beyond the aero tables", ["run", "flying_wing_600_baseline", "--set",
                                                "plant.departure.alpha_min_deg=-89", "--out", "{out}"], 2,
     "alpha_min_deg = -89 deg is beyond the aero tables' alpha span [-10, 40] deg"),
    ("a surface stuck and hard over", ["run", "flying_wing_600_baseline", "--set",
                                       "failures=[{{type: surface_stuck, start_s: 2}}, {{type: surface_hardover, "
                                       "direction: negative, start_s: 2}}]", "--out", "{out}"], 2,
     "failures[0] (surface_stuck) and failures[1] (surface_hardover) both fail the plant's control"),
    ("elevon travel of 720 deg", ["run", "flying_wing_600_baseline", "--set", "plant.actuator.position_limit_deg=720",
                                  "--out", "{out}"], 2, "plant.actuator.position_limit_deg"),
    ("a state set before the trim", ["run", "f16_600_baseline", "--set", "plant.set_before_trim.velocities/vt-fps=900",
                                     "--out", "{out}"], 2, "'velocities/vt-fps': the trim sets the aircraft's state"),
    # the command-to-surface gain of a mapping: the derivatives (per unit of surface) look right
    ("a reversed control scale", ["linearize", "--scenario", "aircraft/f16", "--set",
                                  "plant.controls.elevator.scale=-2.293577981651376"], 2,
     "plant.controls.elevator.scale (-2.29358): a command moves plant.controls.elevator.position"),
    ("a control scale 11 times too small, by trim", ["trim", "--scenario", "aircraft/f16", "--set",
                                                     "plant.controls.elevator.scale=0.2"], 2,
     "by 0.0872 times itself at trim"),
    ("a control that moves another surface, by trim", ["trim", "--scenario", "aircraft/f16", "--set",
                                                       "plant.controls.elevator.property=fcs/rudder-cmd-norm"], 2,
     "did not move plant.controls.elevator.position"),
    # the alpha autopilot's design measures x = [alpha, q] (rad, rad/s) and controls y = alpha
    ("alpha autopilot, alpha state of reversed sign", ["run", "f16_600_baseline", "--set",
                                                       "plant.states.alpha_rad.scale=-1", "--out", "{out}"], 2,
     "plant.states: the alpha autopilot measures x = [alpha - alpha_trim in rad, q in rad/s]"),
    ("alpha autopilot, alpha state in degrees", ["run", "f16_600_baseline", "--set",
                                                 "plant.states.alpha_rad.scale=57.29577951308232", "--out",
                                                 "{out}"], 2, "alpha_rad: aero/alpha-rad x 57.2958"),
    ("alpha autopilot, a third state", ["run", "f16_600_baseline", "--set",
                                        "plant.states.theta_rad={{property: attitude/theta-rad}}", "--out", "{out}"],
     2, "map exactly two states"),
    ("alpha autopilot, output of reversed sign", ["run", "f16_600_baseline", "--set",
                                                  "plant.outputs.alpha.of={{alpha_rad: -1.0}}", "--out", "{out}"], 2,
     "plant.outputs: the alpha autopilot controls y = alpha - alpha_trim in rad"),
    ("margins, a mapping without alpha", ["margins", "f16_600_baseline", "--set",
                                          "plant.states.alpha_rad.property=aero/alpha-radd", "--out", "{out}"], 2,
     "alpha_rad: aero/alpha-radd x 1"),
    # trim and linearize --scenario name the file whose plant section fails, as run does
    ("trim of a mapping with a misspelt property", ["trim", "--scenario", "{d}/typo_mapping.yaml"], 2,
     "typo_mapping.yaml: model 'f16' has no property named in the mapping: plant.states.alpha_rad.property"),
    ("linearize of a mapping that does not trim", ["linearize", "--scenario", "{d}/slow_mapping.yaml"], 2,
     "slow_mapping.yaml: trim failed at f16: V = 40 ft/s"),
    # a trim outside the mapping's own departure bounds departed at t = 0, reported as the loop's
    ("departure bound the trim is outside", ["run", "f16_600_baseline", "--set", "plant.departure.alpha.max=0.5",
                                             "--out", "{out}"], 2,
     "is outside its departure bounds (plant.departure) already: alpha: aero/alpha-deg = 1.307 outside [-10, 0.5]"),
    # a scale of 0: an output drawn flat; a departure bound's, named at its own key
    ("departure bound of scale 0", ["run", "f16_600_baseline", "--set", "plant.departure.q.scale=0",
                                    "--out", "{out}"], 2, "key 'plant.departure.q.scale': scale must not be 0"),
    ("output display scale 0", ["run", "f16_600_baseline", "--set", "plant.outputs.alpha.display_scale=0",
                                "--out", "{out}"], 2,
     "key 'plant.outputs.alpha.display_scale': display_scale must not be 0"),
    # two log columns of one name: Parquet refused them after the whole flight, in a traceback
    ("a channel named as a control's logged column", ["run", "f16_600_baseline", "--set",
                                                      "plant.channels.elevator_pos_rad={{property: fcs/elevator-pos-rad}}",
                                                      "--out", "{out}"], 2,
     "the log would hold two columns named 'elevator_pos_rad'"),
    ("a channel named as the control", ["run", "f16_600_baseline", "--set",
                                        "plant.channels.u={{property: aero/qbar-psf}}", "--out", "{out}"], 2,
     "the log would hold two columns named 'u'"),
    # bench margins linearises the mapping itself: its errors were tracebacks
    ("margins, a property the model lacks", ["margins", "f16_600_baseline", "--set",
                                             "plant.channels.mach.property=velocities/mach-typo", "--out", "{out}"],
     2, "f16_600_baseline: cannot be flown: JSBSimMappingError: model 'f16' has no property named in the mapping: "
        "plant.channels.mach.property"),
    ("margins, a reversed control scale", ["margins", "f16_600_baseline", "--set",
                                           "plant.controls.elevator.scale=-2.293577981651376", "--out", "{out}"], 2,
     "plant.controls.elevator.scale (-2.29358): a command moves plant.controls.elevator.position"),
    # a baseline has no law to refuse it, but its reference model would diverge to 1e84
    ("unstable simple design, baseline", ["run", "simple_baseline", "--set", "controller.k_state=[-8,-4]",
                                          "--out", "{out}"], 2, "controller.k_p, k_i, k_state"),
    ("dt above duration", ["run", "simple_augmented", "--set", "dt_s=5", "--set", "duration_s=1",
                           "--out", "{out}"], 2, "dt_s must not exceed"),
    # --set syntax
    ("--set without =", ["run", "simple_augmented", "--set", "nn.gamma1", "--out", "{out}"], 2, "KEY=VALUE"),
    ("--set into a value", ["run", "simple_augmented", "--set", "duration_s.x=1", "--out", "{out}"], 2,
     "is not a section"),
    ("--set with an empty key part", ["run", "simple_augmented", "--set", "nn..gamma1=5", "--out", "{out}"], 2,
     "--set 'nn..gamma1=5': the key 'nn..gamma1' has an empty or spaced part"),
    ("--set with a leading dot", ["run", "simple_augmented", "--set", ".gamma1=5", "--out", "{out}"], 2,
     "--set '.gamma1=5': the key '.gamma1' has an empty or spaced part"),
    ("--set an entry of a list", ["run", "simple_augmented", "--set", "controller.k_state.0=5", "--out", "{out}"],
     2, "'controller.k_state' is not a section; it is a list: set it whole, e.g. controller.k_state=[...]"),
    ("--set extends", ["run", "simple_augmented", "--set", "extends=simple_baseline", "--out", "{out}"], 2,
     "override extends: 'extends' is read from the file, before any override applies"),
    # raised while assembling (after validation)
    ("q_diag of the wrong length", ["run", "simple_augmented", "--set", "nn.q_diag=[1,2]", "--out", "{out}"],
     2, "nn.q_diag needs 3"),
    ("untrimmable slow", ["run", "{d}/flight.yaml", "--set", "plant.speed_fps=50", "--out", "{out}"], 2,
     "cannot be flown"),
    ("untrimmable high", ["run", "{d}/flight.yaml", "--set", "plant.altitude_ft=200000", "--out", "{out}"],
     2, "cannot be flown"),
    ("untrimmable design point", ["run", "{d}/flight.yaml", "--set", "controller.design_speed_fps=50",
                                  "--out", "{out}"], 2, "V = 50 ft/s"),
    # --out
    ("--out is a file", ["run", "{d}/simple.yaml", "--out", "{d}/a_file"], 2, "not a directory"),
    ("--out below a file", ["run", "{d}/simple.yaml", "--out", "{d}/a_file/run"], 2, "is a file"),
    ("--out a foreign directory", ["run", "{d}/simple.yaml", "--out", "{d}/foreign"], 2,
     "does not look like a bench output"),
    ("--out is the current directory", ["run", "{d}/simple.yaml", "--out", "."], 2, "current directory"),
    ("compare --out a file", ["compare", "{run}", "{run}", "--out", "{d}/a_file"], 2, "not a directory"),
    # the next bench run into the run replaced the comparison with it
    ("compare --out inside a run", ["compare", "{run}", "{run}", "--force", "--out", "{run}/cmp"], 2,
     "/run/cmp: is inside the run directory"),
    ("run --out inside a run", ["run", "simple_baseline", "--out", "{run}/sub"], 2,
     "/run/sub: is inside the run directory"),
    ("sweep --out a file", ["sweep", "{d}/sweep_ok.yaml", "--out", "{d}/a_file"], 2, "not a directory"),
    ("reproduce --out a file", ["reproduce", "--cases", "simple", "--out", "{d}/a_file"], 2, "not a directory"),
    ("export --out below a file", ["export", "{run}", "--format", "csv", "--out", "{d}/a_file/log.csv"], 2,
     "a_file is a file, not a directory"),
    ("view --out below a file", ["view", "{run}", "--out", "{d}/a_file/view.html"], 2,
     "a_file is a file, not a directory"),
    ("export --out a directory", ["export", "{run}", "--format", "mat", "--out", "{d}/foreign"], 2,
     "foreign: is a directory; give the name of the file to write"),
    ("margins --out below a file", ["margins", "{d}/flight.yaml", "--out", "{d}/a_file/m"], 2,
     "a_file is a file, not a directory"),
    ("delay-margin --out a file", ["delay-margin", "{d}/simple.yaml", "--out", "{d}/a_file"], 2,
     "a_file: exists and is not a directory"),
    ("gain-margin --out a run", ["gain-margin", "{d}/simple.yaml", "--out", "{run}"], 2,
     "holds a run (log.parquet, summary.json); this command would write its files among them"),
    # compare
    ("compare a missing run", ["compare", "{run}", "{d}/absent", "--out", "{out}"], 2, "absent: no log.parquet"),
    ("compare a truncated log", ["compare", "{run}", "{d}/truncated", "--out", "{out}"], 2, "truncated"),
    ("compare a corrupt summary", ["compare", "{run}", "{d}/badsummary", "--out", "{out}"], 2,
     "summary.json is not valid JSON"),
    ("compare a foreign parquet", ["compare", "{run}", "{d}/not_a_log.parquet", "--out", "{out}"], 2,
     "not_a_log.parquet: not_a_log.parquet is a Parquet file but not a bench run log"),
    ("compare an unfinished run", ["compare", "{run}", "{d}/unfinished", "--out", "{out}"], 2,
     "unfinished run"),
    ("compare into an input", ["compare", "{run}", "{run}", "--out", "{run}"], 2, "would replace the run"),
    ("compare a log beside another run's summary", ["compare", "{run}", "{d}/mixed", "--out", "{out}"], 2,
     "mixed: summary.json and log.parquet are not of one run (the summary's is 'simple_augmented', 301 "
     "steps; the log's 'simple_baseline', 501 rows)"),
    ("export a sweep's directory", ["export", "{d}/a_sweep", "--format", "csv"], 2,
     "a_sweep: no log.parquet: this is a sweep (cases, results.parquet), not a run; it holds no run's log"),
    ("view a reproduce report", ["view", "{d}/a_report"], 2,
     "a_report: no log.parquet: this is a reproduce report (report.md), not a run; the runs in it are "
     "directories such as"),
    # sweeps
    ("binary sweep", ["sweep", "{d}/sweep_binary.yaml", "--out", "{out}"], 2, "binary file"),
    ("latin-1 sweep", ["sweep", "{d}/sweep_latin1.yaml", "--out", "{out}"], 2, "not UTF-8"),
    ("NaN in a grid", ["sweep", "{d}/sweep_nan.yaml", "--out", "{out}"], 2, "grid.nn.k_z[1]"),
    ("inf in set", ["sweep", "{d}/sweep_nan_set.yaml", "--out", "{out}"], 2, "set.nn.gamma1"),
    ("inf in a range", ["sweep", "{d}/sweep_nan_range.yaml", "--out", "{out}"], 2, "random.ranges"),
    # half the draws fail their key's own bound: each was a failed case (exit 1, an output written)
    ("a range reaching below a bound", ["sweep", "{d}/sweep_range_below_zero.yaml", "--out", "{out}"], 2,
     "sweep_range_below_zero.yaml: key 'random.ranges.nn.gamma1': its draws near the low end: Input should "
     "be greater than 0 (got -4.999999999999999) (base 'simple_augmented', simple_augmented.yaml)"),
    ("a range over a boolean", ["sweep", "{d}/sweep_range_boolean.yaml", "--out", "{out}"], 2,
     "key 'random.ranges.nn.enabled': its draws near the low end: Input should be a valid boolean"),
    ("evaluate --ranges reaching below a bound", ["evaluate", "simple_augmented", "--quick", "--ranges",
                                                  "{d}/sweep_range_below_zero.yaml", "--out", "{out}"], 2,
     "key 'random.ranges.nn.gamma1': its draws near the low end"),
    ("a range wider than a float", ["sweep", "{d}/sweep_range_overflow.yaml", "--out", "{out}"], 2,
     "key 'random': range of 'nn.k_z': its width 1e+308 - (-1e+308) overflows a float"),
    # the fragment's own path, not the sweep's wording of it (which read "extends: [..., <sweep>: base ...]")
    ("sweep over a fragment", ["sweep", "{d}/sweep_fragment.yaml", "--out", "{out}"], 2,
     "sweep_fragment.yaml: base 'a4' (a4.yaml) with 'set': a scenario fragment (a plant, no controller, "
     "command, duration_s, dt_s), not a whole scenario: fly a scenario that extends it and adds those, e.g. "
     "'extends: [flying_wing_300_baseline.yaml, aircraft/a4.yaml]'"),
    # a value no member of a union takes: one line at the union's key, not one per member at
    # 'base.str' and 'base.dict[str,str]'
    ("sweep base a number", ["sweep", "{d}/sweep_base_number.yaml", "--out", "{out}"], 2,
     "sweep_base_number.yaml: key 'base': Input should be a valid string, or a valid dictionary (got 5)"),
    ("an input scale neither a number nor a list", ["run", "simple_augmented", "--set", "nn.input_scale.z=abc",
                                                    "--out", "{out}"], 2,
     "key 'nn.input_scale.z': Input should be a valid number, or expected a list (one '- ' item per entry) "
     "(got 'abc', a text)"),
    # a shipped directory's name: "scenarios/sweeps: cannot be read: Is a directory", naming neither
    ("sweep base a directory", ["sweep", "{d}/sweep_base_directory.yaml", "--out", "{out}"], 2,
     "sweep_base_directory.yaml: key 'base': no scenario 'sweeps'"),
    # round(lo / step) overflowed: an OverflowError traceback
    ("a step too fine for its range", ["sweep", "{d}/sweep_step_tiny.yaml", "--out", "{out}"], 2,
     "key 'random': step of 'nn.k_z', 9.99989e-321, is too fine for its range [1.0, 2.0]"),
    # a slack of 1e-9 steps let it by: every draw was 0, outside [1, 2]
    ("a step of 1e300 over [1, 2]", ["sweep", "{d}/sweep_step_huge.yaml", "--out", "{out}"], 2,
     "key 'random.step.nn.k_z': step 1e+300 is larger than the width 1 of its range [1, 2]"),
    # the draw 1e-9 of the width in from the low end is 1e291: the error was blamed on the low end
    ("a range past a bound at its high end", ["sweep", "{d}/sweep_range_wide.yaml", "--out", "{out}"], 2,
     "key 'random.ranges.nn.hidden_neurons': its draws near the high end: Input should be less than or equal "
     "to 1000 (got 9.99999e+299, a whole number)"),
    ("1e7 random cases", ["sweep", "{d}/sweep_too_many.yaml", "--out", "{out}"], 2, "MAX_CASES"),
    ("sweep unknown key", ["sweep", "{d}/sweep_unknown_key.yaml", "--out", "{out}"], 2, "nn.gama1"),
    ("sweep grid and cases", ["sweep", "{d}/sweep_two_sources.yaml", "--out", "{out}"], 2, "exactly one"),
    ("no such sweep", ["sweep", "no_such_sweep", "--out", "{out}"], 2, "no such sweep file"),
    ("--workers 0", ["sweep", "{d}/sweep_ok.yaml", "--workers", "0", "--out", "{out}"], 2, "--workers"),
    ("--dask not an address", ["sweep", "{d}/sweep_ok.yaml", "--dask", "notanaddress", "--out", "{out}"], 2,
     "not a scheduler address"),
    ("--dask nobody there", ["sweep", "{d}/sweep_ok.yaml", "--dask", "tcp://127.0.0.1:1", "--out", "{out}"], 2,
     "cannot reach a scheduler"),
    # reproduce and the aircraft commands
    ("reproduce unknown case", ["reproduce", "--cases", "nope", "--out", "{out}"], 2, "no such case"),
    ("reproduce bad --set", ["reproduce", "--cases", "simple", "--set", "nn.gama1=3", "--out", "{out}"], 2,
     "nn.gama1"),
    ("trim untrimmable", ["trim", "--speed-fps", "50", "--altitude-ft", "5000"], 2, "trim failed"),
    ("linearize untrimmable", ["linearize", "--speed-fps", "5000", "--altitude-ft", "5000"], 2, "trim"),
    ("trim negative speed", ["trim", "--speed-fps", "-300", "--altitude-ft", "5000"], 2,
     "--speed-fps -300.0: Input should be greater than 0"),
    ("linearize NaN speed", ["linearize", "--speed-fps", "nan", "--altitude-ft", "5000"], 2, "--speed-fps nan"),
    ("trim infinite altitude", ["trim", "--speed-fps", "300", "--altitude-ft", "inf"], 2, "--altitude-ft inf"),
    ("trim below the terrain", ["trim", "--speed-fps", "300", "--altitude-ft", "-7000"], 2, "below the terrain"),
    ("gust after the end", ["run", "{d}/flight.yaml", "--set", "uncertainty.gust.magnitude_fps=20",
                            "--set", "uncertainty.gust.start_s=5", "--out", "{out}"], 2,
     "uncertainty.gust.start_s = 5 s is at or after the run's end"),
    ("CG shift beyond the chord", ["run", "{d}/flight.yaml", "--set",
                                   "failures=[{{type: cg_shift, aft_in: 1000, start_s: 0.5}}]", "--out", "{out}"], 2,
     "moves the CG by more than the mean chord (162 in)"),
    # a file of another kind than the command takes: named for what it is, in one line
    ("run a sweep file", ["run", "{d}/kind_sweep.yaml", "--out", "{out}"], 2,
     "this is a sweep file (run it with bench sweep), not a scenario"),
    ("stuck surface on a polynomial plant", ["run", "{d}/simple.yaml", "--set",
                                             "failures=[{{type: surface_stuck, start_s: 0.5}}]", "--out", "{out}"], 2,
     "failures[0] (surface_stuck): plant 'simple_true' has no surface the bench can fail"),
    ("CG shift on a polynomial plant", ["run", "{d}/simple.yaml", "--set",
                                        "failures=[{{type: cg_shift, aft_in: 2, start_s: 0.5}}]", "--out", "{out}"], 2,
     "failures[0] (cg_shift): plant 'simple_true' has no mass properties"),
    ("Q not positive definite", ["run", "{d}/simple.yaml", "--set", "nn.q_diag=[1, -1, 1]", "--out", "{out}"], 2,
     "key 'nn.q_diag': every entry must be > 0 (Q positive definite), got [1.0, -1.0, 1.0]"),
    ("run a scenario fragment", ["run", "aircraft/a4", "--out", "{out}"], 2,
     "a scenario fragment (a plant, no controller, command, duration_s, dt_s), not a whole scenario: "
     "fly a scenario that extends it and adds those, e.g. 'extends: [flying_wing_300_baseline.yaml, "
     "aircraft/a4.yaml]'"),
    ("sweep a scenario", ["sweep", "{d}/simple.yaml", "--out", "{out}"], 2,
     "this is a scenario (fly it with bench run), not a sweep file"),
    # "cannot be read: No such file or directory", with the path made absolute from the cwd
    ("evaluate --failures no such set", ["evaluate", "simple_baseline", "--quick", "--failures", "no_such_set",
                                         "--out", "{out}"], 2,
     "--failures no_such_set: no_such_set: no such failure-set file (nor a shipped one of that name in "),
    ("evaluate --failures a scenario", ["evaluate", "simple_baseline", "--quick", "--failures", "{d}/simple.yaml",
                                        "--out", "{out}"], 2, "this is a scenario (fly it with bench run), not a failure-set"),
    ("margins untrimmable", ["margins", "{d}/flight_untrimmable.yaml", "--out", "{out}"], 2,
     "flight_untrimmable.yaml: cannot be flown: trim failed"),
    ("delay-margin untrimmable", ["delay-margin", "{d}/flight_untrimmable.yaml", "--out", "{out}"], 2,
     "flight_untrimmable.yaml: cannot be flown: trim failed"),
    ("gain-margin untrimmable", ["gain-margin", "{d}/flight_untrimmable.yaml", "--out", "{out}"], 2,
     "flight_untrimmable.yaml: cannot be flown: trim failed"),
    # an empty argument: --out '' flew into the default directory, a scenario '' was "a directory"
    ("run --out empty", ["run", "{d}/simple.yaml", "--out", ""], 2,
     "bench run: --out is empty; give a value, or leave the option out for its default"),
    ("sweep --out empty", ["sweep", "{d}/sweep_ok.yaml", "--out", " "], 2, "bench sweep: --out is empty"),
    ("evaluate --failures empty", ["evaluate", "simple_augmented", "--quick", "--failures", "", "--out", "{out}"],
     2, "bench evaluate: --failures is empty"),
    ("an empty scenario name", ["run", "", "--out", "{out}"], 2, "bench run: the scenario is empty; give a value"),
    # bench margins designs the loop itself: its ValueErrors were tracebacks, as assembly's are not
    # (an alpha loop this fast is now refused when the scenario is validated, as a run refuses it)
    ("margins of gains that overflow", ["margins", "flying_wing_600_baseline", "--set",
                                        "controller.omega_n_rad_s=1e150", "--out", "{out}"], 2,
     "controller: the q loop's bandwidth 1/tau_q"),
    ("margins of an input gain that overflows", ["margins", "flying_wing_600_baseline", "--set",
                                                 "uncertainty.input_gain=1e308", "--out", "{out}"], 2,
     "flying_wing_600_baseline: cannot be flown: "),
    # the --set replaced every candidate's draw: the search varied nothing and reported values not flown
    ("search --set of a searched key", ["search", "monte_carlo_600", "--requirement", "elevon_off_stop",
                                        "--budget", "1", "--set", "plant.actuator.zeta=0.8", "--out", "{out}"], 2,
     "monte_carlo_600.yaml: key 'random.ranges.plant.actuator.zeta': searched over in every run, so "
     "plant.actuator.zeta = 0.8, which the search is told to set, would replace each candidate's value"),
    # 10^(1e308 / 20): an OverflowError traceback counting the bisection's steps
    ("gain-margin --max-gain-db 1e308", ["gain-margin", "simple_augmented", "--max-gain-db", "1e308"], 2,
     "--max-gain-db 1e+308: a loop gain of 10^(+-1e+308 / 20) times the scenario's own (1) is beyond double "
     "precision; give at most 6005 dB"),
    # argparse
    ("unknown command", ["fly"], 2, "invalid choice"),
    ("run without a scenario", ["run"], 2, "required"),
    ("bad --workers type", ["sweep", "x", "--workers", "two"], 2, "invalid int value"),
]


def _make_run(root: Path) -> Path:
    from bench.flight.experiment import run_scenario
    run = root / "run"
    run_scenario("simple_baseline", {"duration_s": 0.5}, out_dir=run, plots=False)
    return run


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("bad_inputs")
    for name, content in FILES.items():
        (d / name).write_bytes(content if isinstance(content, bytes) else content.encode())
    (d / "simple.yaml").write_text(SIMPLE)
    (d / "flight.yaml").write_text(FLIGHT)
    (d / "foreign").mkdir()
    (d / "foreign" / "thesis.tex").write_text("precious\n")
    run = _make_run(d)
    for name in ("truncated", "badsummary", "unfinished"):
        shutil.copytree(run, d / name)
    log = (d / "truncated" / "log.parquet").read_bytes()
    (d / "truncated" / "log.parquet").write_bytes(log[: len(log) // 2])
    (d / "badsummary" / "summary.json").write_text('{"run": {"departed": fal')
    (d / "unfinished" / "summary.json").unlink()
    from bench.flight.experiment import run_scenario
    shutil.copytree(run, d / "mixed")        # another run's summary copied beside the log
    run_scenario("simple_augmented", {"duration_s": 0.3}, out_dir=d / "other", plots=False)
    shutil.copy(d / "other" / "summary.json", d / "mixed" / "summary.json")
    (d / "a_sweep" / "cases").mkdir(parents=True)
    (d / "a_sweep" / "results.parquet").write_bytes(b"")
    (d / "a_report").mkdir()
    (d / "a_report" / "report.md").write_text("# report\n")
    shutil.copytree(run, d / "a_report" / "simple_baseline")
    import pandas as pd
    pd.DataFrame({"a": [1.0, 2.0]}).to_parquet(d / "not_a_log.parquet")
    return d


@pytest.mark.parametrize("argv, status, fragment", [c[1:] for c in CATALOGUE], ids=[c[0] for c in CATALOGUE])
def test_bad_input_is_one_message_and_its_status(workdir, argv, status, fragment, capsys, monkeypatch, recwarn):
    out = workdir / "out_never_written"
    monkeypatch.chdir(workdir)
    args = [a.format(d=workdir, run=workdir / "run", out=out) for a in argv]
    before = json.loads((workdir / "run" / "summary.json").read_text())
    try:
        code = main(args)
    except SystemExit as exc:   # argparse usage errors
        code = exc.code
    err = capsys.readouterr().err
    assert code == status, err
    assert fragment in err
    assert "Traceback" not in err
    # numpy's own "overflow encountered" lines would print beside the one message
    assert not [str(w.message) for w in recwarn if issubclass(w.category, RuntimeWarning)]
    assert not out.exists()
    assert not [p for p in workdir.iterdir() if ".tmp-" in p.name or ".old-" in p.name]
    assert (workdir / "foreign" / "thesis.tex").read_text() == "precious\n"
    assert json.loads((workdir / "run" / "summary.json").read_text()) == before


def test_catalogue_size():
    """The count reported for the catalogue (one entry per bad input or fault)."""
    assert len(CATALOGUE) == len({c[0] for c in CATALOGUE}) >= 60
