"""Generate the JSBSim flying-wing model from its design parameters.

This script is the single source of every number in
``aircraft/flying_wing/flying_wing.xml`` and ``aircraft/flying_wing/Engines/*.xml``:
edit the parameters here and run::

    python data/aero/make_flying_wing.py

The aircraft is a made-up tailless UCAV-class flying wing (X-45A/X-47A-like
planform, scaled to 20,000 lb).  Each aerodynamic table is computed from a
textbook estimate named next to its parameters below and written with a comment
saying so.  ``tests/test_flying_wing_model.py`` checks that the XML on disk is
what this script writes.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench.config.flying_wing import ActuatorConfig  # noqa: E402  (single source of defaults)
from bench.config.flying_wing import (AERO_SCALE_PROPERTIES, AERO_TABLE_ALPHA_DEG,  # noqa: E402
                                      AERO_TABLE_MACH_MAX, AeroScaleConfig)

AIRCRAFT_DIR = ROOT / "aircraft" / "flying_wing"

# ----------------------------------------------------------------------------- geometry, mass
WEIGHT_LB = 20_000.0        # gross weight in the test condition (X-45C ~ 36,500 lb, X-45A ~ 12,000 lb)
FUEL_LB = 2_000.0           # fuel on board (frozen by the plant: constant-mass 3-DoF study)
S_FT2 = 600.0               # reference (wing) area
B_FT = 50.0                 # span -> aspect ratio 4.17 (X-45C: 49 ft span)
CBAR_FT = 13.5              # mean aerodynamic chord (S/b = 12 ft; MAC of a tapered delta is larger)
SWEEP_LE_DEG = 35.0         # leading-edge sweep (X-45C ~ 55 deg LE; X-47A/B ~ 35-55 deg)
SWEEP_MAXT_DEG = 30.0       # sweep of the maximum-thickness line, for the DATCOM lift slope
IXX_SLUGFT2 = 60_000.0      # roll inertia: k_x ~ 0.2 b (span-loaded wing, Raymer 16.3 radii of gyration)
IYY_SLUGFT2 = 35_000.0      # pitch inertia: k_y ~ 7.5 ft ~ 0.25 of a 30-ft root chord
IZZ_SLUGFT2 = 90_000.0      # yaw inertia: ~ Ixx + Iyy (flat body)
CG_X_IN = 200.0             # structural x of the CG; AERORP placed on it (moments quoted about the CG)

# ----------------------------------------------------------------------------- aerodynamics
AR = B_FT**2 / S_FT2
ETA_AIRFOIL = 0.95          # airfoil lift-slope efficiency (Raymer, Eq. 12.6)
CL0 = 0.0                   # zero-lift alpha ~ 0 for a reflexed flying-wing section
CM0 = 0.010                 # reflex camber: positive zero-lift moment (engineering estimate)
STATIC_MARGIN_LOW_M = 0.05  # static margin, fraction of MAC, subsonic (stable, a few % MAC)
STATIC_MARGIN_M09 = 0.10    # aft shift of the aerodynamic centre in the transonic (Mach tuck)
ALPHA_STALL_LOW_M_DEG = 16.0    # stall alpha at M <= 0.3 (swept low-AR wing, CLmax ~ 1.0)
ALPHA_STALL_M09_DEG = 11.0      # stall alpha falls with Mach (shock-induced separation), estimate
STALL_SHARPNESS = 50.0          # sigmoid blending rate, 1/rad (Beard & McLain use 50; 25 leaked stall into trim alpha)
CM_PITCH_UP = 0.03              # post-stall pitch-up of a swept wing (tip stall), estimate
CD0 = 0.010                 # clean LO flying wing: Cfe 0.0035 x Swet/Sref 2.3 + 0.002 misc (Raymer 12.5)
MACH_DD = 0.80              # drag-divergence Mach of a ~10 % thick, 30-deg swept section
CMQ_LOW_M = -2.0            # pitch damping per rad of q c/(2V); tailless wings -1 .. -3 (estimate)
TAU_ELEVON = 0.45           # flap effectiveness, cf/c ~ 0.25 (Raymer Fig. 16.7 / Nelson Fig. 2.21)
S_ELEVON_FRACTION = 0.45    # flapped area fraction (outboard elevons)
ELEVON_ARM_MAC = 0.45       # elevon centre of pressure 0.45 MAC aft of the CG (swept outboard panels)
CY_BETA = -0.10             # side force, per rad (no fins: small)
CL_BETA = -0.05             # dihedral effect from sweep, per rad (stable)
CN_BETA = 0.02              # weathercock, per rad: assumed small but positive (yaw augmentation)
CL_P = -0.30                # roll damping per rad of p b/(2V) (Nelson Table B)
CN_R = -0.05                # yaw damping per rad of r b/(2V), low for a tailless aircraft
CL_R = 0.05                 # roll due to yaw rate
CN_P = -0.01                # yaw due to roll rate

# ----------------------------------------------------------------------------- propulsion
MIL_THRUST_LB = 8_000.0     # sea-level static dry thrust (between the F124 6,300 lb and F404 11,000 lb)
THRUST_DENSITY_EXP = 0.8    # thrust lapse ~ sigma^0.8 (Raymer Eq. 10.?: low-BPR turbofan, estimate)

ALPHA_DEG = np.array([-10, -8, -6, -4, -3, -2, -1, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13,
                      14, 15, 16, 17, 18, 20, 22, 25, 30, 40], dtype=float)
MACH = np.array([0.0, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9])
assert (ALPHA_DEG[0], ALPHA_DEG[-1]) == AERO_TABLE_ALPHA_DEG, "the departure bounds check this span"
assert MACH[-1] == AERO_TABLE_MACH_MAX, "the wing departs beyond this Mach"


def lift_slope_per_rad(mach: float) -> float:
    """DATCOM/Raymer subsonic lift slope, Eq. 12.6 (S_exposed/S_ref x F = 1 for a flying wing)."""
    beta2 = 1.0 - mach**2
    tan2 = math.tan(math.radians(SWEEP_MAXT_DEG)) ** 2
    return 2 * math.pi * AR / (2 + math.sqrt(4 + AR**2 * beta2 / ETA_AIRFOIL**2 * (1 + tan2 / beta2)))


def alpha_stall_rad(mach: float) -> float:
    """Stall alpha: constant to M 0.3, falling linearly to ALPHA_STALL_M09 at M 0.9."""
    frac = min(max((mach - 0.3) / 0.6, 0.0), 1.0)
    return math.radians(ALPHA_STALL_LOW_M_DEG + frac * (ALPHA_STALL_M09_DEG - ALPHA_STALL_LOW_M_DEG))


def stall_blend(alpha_rad: float, mach: float) -> float:
    """Beard & McLain (Small Unmanned Aircraft, 2012, Eq. 4.10) sigmoid: 0 attached, 1 separated."""
    a0, m = alpha_stall_rad(mach), STALL_SHARPNESS
    num = 1 + math.exp(-m * (alpha_rad - a0)) + math.exp(m * (alpha_rad + a0))
    den = (1 + math.exp(-m * (alpha_rad - a0))) * (1 + math.exp(m * (alpha_rad + a0)))
    return num / den


def static_margin(mach: float) -> float:
    frac = min(max((mach - 0.6) / 0.3, 0.0), 1.0)
    return STATIC_MARGIN_LOW_M + frac * (STATIC_MARGIN_M09 - STATIC_MARGIN_LOW_M)


def cl(alpha_rad: float, mach: float) -> float:
    """Attached linear lift blended into flat-plate lift 2 sin^2(a) cos(a) sign(a) past stall."""
    s = stall_blend(alpha_rad, mach)
    flat = 2 * math.copysign(1.0, alpha_rad) * math.sin(alpha_rad) ** 2 * math.cos(alpha_rad)
    return (1 - s) * (CL0 + lift_slope_per_rad(mach) * alpha_rad) + s * flat


def alpha_cl_max_deg(mach: float) -> float:
    """The alpha of the table (:data:`ALPHA_DEG`) where CL is largest at ``mach``, deg."""
    return float(ALPHA_DEG[int(np.argmax([cl(math.radians(a), mach) for a in ALPHA_DEG]))])


#: Top of the alpha range JSBSim's trim searches (``<alphalimits>``): CL max at low Mach (13 deg
#: at M 0.3, CL 0.77).  The trim brackets alpha between the limits; a top past stall, where CL
#: has fallen (0.56 at 16 deg), leaves a level trim that needs more lift than that unbracketed
#: although the wing can fly it (300 ft/s above 19,000 ft).  At higher Mach CL max comes at a
#: lower alpha, so no level trim lies above this.
ALPHA_TRIM_MAX_DEG = alpha_cl_max_deg(0.3)


def oswald_e() -> float:
    """Raymer Eq. 12.49, swept wing: e = 4.61 (1 - 0.045 A^0.68)(cos L_LE)^0.15 - 3.1."""
    return 4.61 * (1 - 0.045 * AR**0.68) * math.cos(math.radians(SWEEP_LE_DEG)) ** 0.15 - 3.1


def cd(alpha_rad: float, mach: float) -> float:
    """CD0 + Lock wave drag + induced drag, blended into flat-plate normal-force drag past stall."""
    mcrit = MACH_DD - (0.1 / 80.0) ** (1.0 / 3.0)
    wave = 20.0 * (mach - mcrit) ** 4 if mach > mcrit else 0.0
    k = 1.0 / (math.pi * oswald_e() * AR)
    s = stall_blend(alpha_rad, mach)
    attached = k * (lift_slope_per_rad(mach) * alpha_rad) ** 2
    return CD0 + wave + (1 - s) * attached + s * 2 * math.sin(alpha_rad) ** 2


def cm(alpha_rad: float, mach: float) -> float:
    """Moment about the CG: Cm0 - SM * CL (lift acting SM*MAC behind the CG) + post-stall pitch-up."""
    return CM0 - static_margin(mach) * cl(alpha_rad, mach) + CM_PITCH_UP * stall_blend(alpha_rad, mach)


def cl_elevon(alpha_rad: float, mach: float) -> float:
    """Elevon lift per rad: tau * CL_alpha(M) * S_flapped/S, halved in separated flow."""
    s = stall_blend(alpha_rad, mach)
    return TAU_ELEVON * S_ELEVON_FRACTION * lift_slope_per_rad(mach) * (1 - 0.5 * s)


def cm_elevon(alpha_rad: float, mach: float) -> float:
    """Elevon moment per rad: its lift times the arm ELEVON_ARM_MAC behind the CG (negative)."""
    return -ELEVON_ARM_MAC * cl_elevon(alpha_rad, mach)


def cmq(mach: float) -> float:
    """Pitch damping scaled with the lift slope (DATCOM wing Cmq is proportional to CL_alpha)."""
    return CMQ_LOW_M * lift_slope_per_rad(mach) / lift_slope_per_rad(0.2)


def cm_alpha_part(alpha_rad: float, mach: float) -> float:
    """The alpha-dependent part of Cm: ``Cm(alpha, M) - Cm(0, M)`` (what a Cm_alpha scale scales)."""
    return cm(alpha_rad, mach) - cm(0.0, mach)


# ----------------------------------------------------------------------------- XML writers
def _table2d(fn, indent: str) -> str:
    head = indent + "      " + "".join(f"{m:9.2f}" for m in MACH)
    rows = [head]
    for a in ALPHA_DEG:
        vals = "".join(f"{fn(math.radians(a), m):9.5f}" for m in MACH)
        rows.append(f"{indent}{a:6.1f}{vals}")
    return (f"{indent}<table>\n"
            f"{indent}  <independentVar lookup=\"row\">aero/alpha-deg</independentVar>\n"
            f"{indent}  <independentVar lookup=\"column\">velocities/mach</independentVar>\n"
            f"{indent}  <tableData>\n" + "\n".join(rows) + f"\n{indent}  </tableData>\n"
            f"{indent}</table>")


def _table1d_mach(fn, indent: str) -> str:
    rows = "\n".join(f"{indent}    {m:5.2f} {fn(m):9.5f}" for m in MACH)
    return (f"{indent}<table>\n"
            f"{indent}  <independentVar>velocities/mach</independentVar>\n"
            f"{indent}  <tableData>\n{rows}\n{indent}  </tableData>\n{indent}</table>")


def _p(name: str) -> str:
    return f"<property>{name}</property>"


DEG_TO_RAD = math.pi / 180.0


def actuator_xml() -> str:
    """Elevon command path and actuator, in JSBSim's own FCS components.

    Command (stock inputs first): the pilot/script/joystick input
    ``fcs/elevator-cmd-norm`` plus the trim ``fcs/pitch-trim-cmd-norm``
    (where JSBSim's trim leaves its answer), clipped to [-1, 1] and scaled to
    the travel, plus the bench's own position command ``fcs/elevon-cmd-dev-rad``
    (rad, deviation from the trim elevon; 0 for stock users).

    Actuator: second order, rate limit inside the loop, inelastic stops (no
    wind-up), integrated with Heun's method (RK2) on the deviation from the
    trim elevon so that JSBSim's trim (dt = 0: the states cannot move) sees the
    position equal to the trim elevon.  States ``e`` (fcs/elevon-dev-rad) and
    ``r`` (fcs/elevon-rate-rad_sec); per frame, c = command deviation clipped
    to the travel::

        a1 = wn^2 (c - e) - 2 zeta wn r
        rp = clip(r + dt a1, +-R)                     predictor
        a2 = wn^2 (c - e - dt r) - 2 zeta wn rp
        e' = clip(e + dt (r + rp)/2, travel)          corrector, position
        r' = clip(r + dt (a1 + a2)/2, +-R), zeroed when e' sits on a stop
             and r' pushes into it (inelastic stop: no wind-up)

    Stock components (summer, pure_gain, switch, clipto) carry everything but
    the four Heun lines, which stay ``fcs_function``: JSBSim's integrator
    (``<integrator>``, i.e. a trapezoidal PID) clips its output, not its state,
    and a chain of stock integrators evaluated in sequence lags the feedback one
    frame: its step response is 3-4 % off the second order at wn dt = 0.125
    (Heun: 0.16 %; ``tests/test_flying_wing_plant.py`` allows 0.5 %).

    ``fcs/elevon-actuator-bypass`` = 1 makes the actuator ideal (position =
    command): set it before ``FGLinearization``, which holds no actuator
    states and differentiates over one 1/120-s step.
    """
    act = ActuatorConfig()
    dt = _p("simulation/dt")
    wn, z = _p("fcs/elevon-wn-rad_sec"), _p("fcs/elevon-zeta")
    e, r, c = _p("fcs/elevon-dev-rad"), _p("fcs/elevon-rate-rad_sec"), _p("fcs/elevon-cmd-dev-clipped-rad")
    rl = "fcs/elevon-rate-limit-rad_sec"
    travel = "<clipto><min>fcs/elevon-dev-min-rad</min><max>fcs/elevon-dev-max-rad</max></clipto>"
    rate_clip = f"<clipto><min>-{rl}</min><max>{rl}</max></clipto>"

    def accel(pos_error: str, rate: str) -> str:
        return (f"<difference><product>{wn}{wn}{pos_error}</product>"
                f"<product><value>2</value>{z}{wn}{rate}</product></difference>")

    def fn(name: str, body: str, doc: str, clip: str = "", output: str = "") -> str:
        out = f"\n        <output>{output}</output>" if output else ""
        clip = f"\n        {clip}" if clip else ""
        return (f"      <!-- {doc} -->\n      <fcs_function name=\"{name}\">\n"
                f"        <function>{body}</function>{clip}{out}\n      </fcs_function>\n")

    def gain(name: str, inp: str, k: str, doc: str, clip: str = "", output: str = "") -> str:
        out = f"\n        <output>{output}</output>" if output else ""
        clip = f"\n        {clip}" if clip else ""
        return (f"      <!-- {doc} -->\n      <pure_gain name=\"{name}\">\n        <input>{inp}</input>\n"
                f"        <gain>{k}</gain>{clip}{out}\n      </pure_gain>\n")

    def summer(name: str, inputs: tuple[str, ...], doc: str, clip: str = "") -> str:
        ins = "".join(f"        <input>{i}</input>\n" for i in inputs)
        clip = f"        {clip}\n" if clip else ""
        return f"      <!-- {doc} -->\n      <summer name=\"{name}\">\n{ins}{clip}      </summer>\n"

    err1 = f"<difference>{c}{e}</difference>"
    err2 = f"<difference>{c}<sum>{e}<product>{dt}{r}</product></sum></difference>"
    s = f"""  <flight_control name="FCS">
    <!-- Elevon actuator settings: the bench writes them per scenario before each run.
         Defaults mirror bench/config/flying_wing.py::ActuatorConfig (reasons there). -->
    <property value="{act.wn_rad_s}">fcs/elevon-wn-rad_sec</property>
    <property value="{act.zeta}">fcs/elevon-zeta</property>
    <property value="{act.rate_limit_deg_s}">fcs/elevon-rate-limit-deg_sec</property>
    <property value="{act.position_limit_deg}">fcs/elevon-position-limit-deg</property>
    <!-- The bench's position command: deviation from the trim elevon, rad (+ = trailing edge
         down). Stock users leave it 0 and fly fcs/elevator-cmd-norm. -->
    <property value="0">fcs/elevon-cmd-dev-rad</property>
    <!-- 1: ideal actuator (position = command), for FGLinearization. -->
    <property value="0">fcs/elevon-actuator-bypass</property>
    <!-- Actuator states (deviation from trim); the bench zeroes them on reset. -->
    <property value="0">fcs/elevon-dev-rad</property>
    <property value="0">fcs/elevon-rate-rad_sec</property>

    <channel name="Elevon command">
{gain("fcs/elevon-limit-rad", "fcs/elevon-position-limit-deg", repr(DEG_TO_RAD), "travel limit, rad")}\
{gain("fcs/elevon-rate-limit-rad_sec", "fcs/elevon-rate-limit-deg_sec", repr(DEG_TO_RAD), "rate limit, rad/s")}\
{summer("fcs/pitch-cmd-norm", ("fcs/elevator-cmd-norm", "fcs/pitch-trim-cmd-norm"), "stick + trim, normalised (JSBSim's trim moves fcs/pitch-trim-cmd-norm)", "<clipto><min>-1</min><max>1</max></clipto>")}\
{gain("fcs/elevon-stick-rad", "fcs/pitch-cmd-norm", "fcs/elevon-limit-rad", "stick + trim mapped onto the travel, rad")}\
{summer("fcs/elevon-cmd-rad", ("fcs/elevon-stick-rad", "fcs/elevon-cmd-dev-rad"), "total elevon command (logged), rad")}\
{gain("fcs/elevon-trim-rad", "fcs/pitch-trim-cmd-norm", "fcs/elevon-limit-rad", "trim elevon, rad")}\
{summer("fcs/elevon-dev-min-rad", ("-fcs/elevon-limit-rad", "-fcs/elevon-trim-rad"), "travel, as deviation from trim: lower stop")}\
{summer("fcs/elevon-dev-max-rad", ("fcs/elevon-limit-rad", "-fcs/elevon-trim-rad"), "upper stop")}\
{summer("fcs/elevon-cmd-dev-clipped-rad", ("fcs/elevon-cmd-rad", "-fcs/elevon-trim-rad"), "command deviation c, saturated at the travel", travel)}\
    </channel>

    <channel name="Elevon actuator">
{fn("fcs/elevon-accel1-rad_sec2", accel(err1, r), "a1 = wn^2 (c - e) - 2 zeta wn r")}\
{fn("fcs/elevon-rate-pred-rad_sec", f"<sum>{r}<product>{dt}{_p('fcs/elevon-accel1-rad_sec2')}</product></sum>", "predicted rate rp = r + dt a1, at the rate limit", rate_clip)}\
{fn("fcs/elevon-accel2-rad_sec2", accel(err2, _p("fcs/elevon-rate-pred-rad_sec")), "a2 at the predicted state")}\
{fn("fcs/elevon-dev-update", f"<sum>{e}<product><value>0.5</value>{dt}<sum>{r}{_p('fcs/elevon-rate-pred-rad_sec')}</sum></product></sum>", "position state e' = e + dt (r + rp)/2, at the stops", travel, "fcs/elevon-dev-rad")}\
{fn("fcs/elevon-rate-free-rad_sec", f"<sum>{r}<product><value>0.5</value>{dt}<sum>{_p('fcs/elevon-accel1-rad_sec2')}{_p('fcs/elevon-accel2-rad_sec2')}</sum></product></sum>", "rate r' = r + dt (a1 + a2)/2, at the rate limit", rate_clip)}\
      <!-- rate state: zero while the position sits on a stop and pushes into it (no wind-up) -->
      <switch name="fcs/elevon-rate-update">
        <default value="fcs/elevon-rate-free-rad_sec"/>
        <test logic="OR" value="0">
          <test logic="AND">
            fcs/elevon-dev-rad ge fcs/elevon-dev-max-rad
            fcs/elevon-rate-free-rad_sec gt 0
          </test>
          <test logic="AND">
            fcs/elevon-dev-rad le fcs/elevon-dev-min-rad
            fcs/elevon-rate-free-rad_sec lt 0
          </test>
        </test>
        <output>fcs/elevon-rate-rad_sec</output>
      </switch>
{summer("fcs/elevon-actuated-rad", ("fcs/elevon-trim-rad", "fcs/elevon-dev-rad"), "actuator position = trim + e, rad")}\
      <!-- elevon position used by the aerodynamics, rad (also JSBSim's fcs/elevator-pos-rad) -->
      <switch name="fcs/elevon-pos-rad">
        <default value="fcs/elevon-actuated-rad"/>
        <test value="fcs/elevon-cmd-rad">
          fcs/elevon-actuator-bypass eq 1
        </test>
        <clipto><min>-fcs/elevon-limit-rad</min><max>fcs/elevon-limit-rad</max></clipto>
        <output>fcs/elevator-pos-rad</output>
      </switch>
{gain("fcs/elevon-pos-deg", "fcs/elevon-pos-rad", repr(1.0 / DEG_TO_RAD), "elevon position, deg")}\
    </channel>
  </flight_control>
"""
    return s


def aero_scale_xml() -> str:
    """Declarations of the aerodynamic scale factors (uncertainty inputs), default 1 = nominal."""
    nominal = AeroScaleConfig()
    return "\n".join(f'    <property value="{getattr(nominal, key)}">{name}</property>'
                     for key, name in AERO_SCALE_PROPERTIES.items())


def _excess(key: str) -> str:
    """``scale - 1`` of one aerodynamic scale factor: exactly 0 for the nominal model."""
    return f"<difference>{_p(AERO_SCALE_PROPERTIES[key])}<value>1</value></difference>"


def aero_xml() -> str:
    i = "          "
    qs = "<property>aero/qbar-psf</property>\n        <property>metrics/Sw-sqft</property>"
    sc = {key: _p(name) for key, name in AERO_SCALE_PROPERTIES.items()}
    return f"""  <aerodynamics>
    <!-- Alpha/Mach tables computed by data/aero/make_flying_wing.py; references beside each. -->
    <!-- Uncertainty: multiplicative scale factors on the derivatives (bench/config/flying_wing.py,
         AeroScaleConfig). A factor multiplies its term, or (Cm_alpha, CD0) adds (scale - 1) x the part it
         scales; at 1 every added term is exactly 0, so the nominal model is unchanged bit for bit. -->
{aero_scale_xml()}
    <!-- Alpha range JSBSim's trim may search (its default range is too narrow for slow flight): up
         to the alpha of CL max at low Mach, where a level trim's bracket still holds every CL the
         wing can make (make_flying_wing.py, ALPHA_TRIM_MAX_DEG). -->
    <alphalimits unit="DEG"> <min> -10 </min> <max> {ALPHA_TRIM_MAX_DEG} </max> </alphalimits>
    <axis name="LIFT">
      <function name="aero/force/lift_basic">
        <description>CL(alpha, M): DATCOM/Raymer Eq. 12.6 lift slope (compressibility through
          beta = sqrt(1 - M^2)), A = {AR:.2f}, sweep(t/c max) = {SWEEP_MAXT_DEG} deg, blended into flat-plate
          lift past a Mach-dependent stall ({ALPHA_STALL_LOW_M_DEG} deg at M &lt;= 0.3 to {ALPHA_STALL_M09_DEG} deg at M 0.9)
          with the Beard and McLain (2012) sigmoid.</description>
        <product>
        {qs}
{_table2d(cl, i)}
        {sc["cl_alpha"]}
        </product>
      </function>
      <function name="aero/force/lift_elevon">
        <description>CL_delta(alpha, M) x elevon: flap effectiveness tau = {TAU_ELEVON} (Raymer Fig. 16.7,
          cf/c ~ 0.25) on {S_ELEVON_FRACTION:.0%} of the area, scaled by CL_alpha(M); halved when separated.</description>
        <product>
        {qs}
        <property>fcs/elevon-pos-rad</property>
{_table2d(cl_elevon, i)}
        </product>
      </function>
    </axis>
    <axis name="DRAG">
      <function name="aero/force/drag_basic">
        <description>CD(alpha, M) = CD0 {CD0} (Raymer 12.5 equivalent skin friction) + Lock's wave drag
          20 (M - Mcrit)^4, Mdd = {MACH_DD} + induced drag CL^2/(pi e A), e = {oswald_e():.3f} (Raymer Eq. 12.49),
          blended into flat-plate drag 2 sin^2(alpha) past stall.</description>
        <product>
        {qs}
{_table2d(cd, i)}
        </product>
      </function>
      <function name="aero/force/drag_cd0_uncertainty">
        <description>(CD0 scale - 1) x CD0 {CD0}: the zero-lift drag scaled, 0 at the nominal scale 1.</description>
        <product>
        {qs}
        {_excess("cd0")}
        <value>{CD0}</value>
        </product>
      </function>
    </axis>
    <axis name="SIDE">
      <function name="aero/force/side_beta">
        <description>CY_beta = {CY_BETA}/rad: no vertical fins, small (estimate).</description>
        <product>
        {qs}
        <property>aero/beta-rad</property>
        <value>{CY_BETA}</value>
        </product>
      </function>
    </axis>
    <axis name="ROLL">
      <function name="aero/moment/roll_beta">
        <description>Cl_beta = {CL_BETA}/rad: dihedral effect of sweep (Nelson, stable sign).</description>
        <product>
        {qs}
        <property>metrics/bw-ft</property>
        <property>aero/beta-rad</property>
        <value>{CL_BETA}</value>
        </product>
      </function>
      <function name="aero/moment/roll_damp">
        <description>Cl_p = {CL_P} per rad of p b/2V (Nelson Table B.x order of magnitude).</description>
        <product>
        {qs}
        <property>metrics/bw-ft</property>
        <property>aero/bi2vel</property>
        <property>velocities/p-aero-rad_sec</property>
        <value>{CL_P}</value>
        </product>
      </function>
      <function name="aero/moment/roll_r">
        <description>Cl_r = {CL_R} per rad of r b/2V (estimate).</description>
        <product>
        {qs}
        <property>metrics/bw-ft</property>
        <property>aero/bi2vel</property>
        <property>velocities/r-aero-rad_sec</property>
        <value>{CL_R}</value>
        </product>
      </function>
    </axis>
    <axis name="PITCH">
      <function name="aero/moment/pitch_basic">
        <description>Cm(alpha, M) about the CG = Cm0 {CM0} (reflex) - SM(M) CL(alpha, M): lift acting
          SM = {STATIC_MARGIN_LOW_M:.0%} MAC behind the CG up to M 0.6, moving aft to {STATIC_MARGIN_M09:.0%} at M 0.9
          (transonic aft shift), plus a {CM_PITCH_UP} post-stall pitch-up (tip stall of a swept wing). Estimate.</description>
        <product>
        {qs}
        <property>metrics/cbarw-ft</property>
{_table2d(cm, i)}
        </product>
      </function>
      <function name="aero/moment/pitch_alpha_uncertainty">
        <description>(Cm_alpha scale - 1) x [Cm(alpha, M) - Cm(0, M)]: the alpha-dependent part of
          pitch_basic scaled (its slope Cm_alpha times the scale, Cm0 unchanged); 0 at the scale 1.</description>
        <product>
        {qs}
        <property>metrics/cbarw-ft</property>
        {_excess("cm_alpha")}
{_table2d(cm_alpha_part, i)}
        </product>
      </function>
      <function name="aero/moment/pitch_elevon">
        <description>Cm_delta(alpha, M) x elevon = -{ELEVON_ARM_MAC} MAC x CL_delta: elevon lift acting
          behind the CG (positive elevon, trailing edge down, gives a nose-down moment).</description>
        <product>
        {qs}
        <property>metrics/cbarw-ft</property>
        <property>fcs/elevon-pos-rad</property>
{_table2d(cm_elevon, i)}
        {sc["cm_delta"]}
        </product>
      </function>
      <function name="aero/moment/pitch_damp">
        <description>Cm_q(M) per rad of q cbar/2V: {CMQ_LOW_M} at low Mach (tailless wings -1 .. -3,
          engineering estimate), scaled with CL_alpha(M) as in DATCOM.</description>
        <product>
        {qs}
        <property>metrics/cbarw-ft</property>
        <property>aero/ci2vel</property>
        <property>velocities/q-aero-rad_sec</property>
{_table1d_mach(cmq, i)}
        {sc["cm_q"]}
        </product>
      </function>
    </axis>
    <axis name="YAW">
      <function name="aero/moment/yaw_beta">
        <description>Cn_beta = {CN_BETA}/rad: tailless aircraft are near neutral; assumed slightly stable
          (as if yaw augmentation by split drag rudders were active).</description>
        <product>
        {qs}
        <property>metrics/bw-ft</property>
        <property>aero/beta-rad</property>
        <value>{CN_BETA}</value>
        </product>
      </function>
      <function name="aero/moment/yaw_damp">
        <description>Cn_r = {CN_R} per rad of r b/2V: low without fins (estimate).</description>
        <product>
        {qs}
        <property>metrics/bw-ft</property>
        <property>aero/bi2vel</property>
        <property>velocities/r-aero-rad_sec</property>
        <value>{CN_R}</value>
        </product>
      </function>
      <function name="aero/moment/yaw_p">
        <description>Cn_p = {CN_P} per rad of p b/2V (estimate).</description>
        <product>
        {qs}
        <property>metrics/bw-ft</property>
        <property>aero/bi2vel</property>
        <property>velocities/p-aero-rad_sec</property>
        <value>{CN_P}</value>
        </product>
      </function>
    </axis>
  </aerodynamics>
"""


def aircraft_xml() -> str:
    empty_lb = WEIGHT_LB - FUEL_LB
    # One contact: JSBSim needs one to load; it never touches in flight, and each contact
    # costs its ground query every step (three had been 9 % of the bare step, same flight).
    contacts = "\n".join(
        f"""    <contact type="BOGEY" name="{n}">
      <!-- below the CG: never touches in flight; the one contact JSBSim needs to load a model -->
      <location unit="IN"> <x> {x} </x> <y> {y} </y> <z> -60 </z> </location>
      <static_friction> 0.8 </static_friction> <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.02 </rolling_friction>
      <spring_coeff unit="LBS/FT"> 60000 </spring_coeff>
      <damping_coeff unit="LBS/FT/SEC"> 20000 </damping_coeff>
      <max_steer unit="DEG"> 0 </max_steer> <brake_group> NONE </brake_group> <retractable> 0 </retractable>
    </contact>""" for n, x, y in (("GROUND_POINT", CG_X_IN, 0),))
    return f"""<?xml version="1.0"?>
<!-- GENERATED by data/aero/make_flying_wing.py: edit the parameters there, not this file. -->
<fdm_config name="flying_wing" version="2.0" release="ALPHA">
  <fileheader>
    <author> nn-augmentation-bench </author>
    <description> Made-up tailless UCAV-class flying wing (X-45/X-47-like), {WEIGHT_LB:.0f} lb,
      for the pitch-plane flight-control example of "Neural-Network Augmentation of Existing
      Linear Controllers". Parameters and their reasons: aircraft/flying_wing/README.md. </description>
  </fileheader>

  <!-- Spherical, non-rotating Earth (mean radius, standard GM, J2 = 0): with
       simulation/gravity-model 0 a symmetric aircraft stays in its plane of symmetry. -->
  <planet name="spherical non-rotating Earth">
    <semimajor_axis unit="FT"> 20902255.0 </semimajor_axis>
    <semiminor_axis unit="FT"> 20902255.0 </semiminor_axis>
    <rotation_rate unit="RAD/SEC"> 0.0 </rotation_rate>
    <GM unit="FT3/SEC2"> 14076443110000000.0 </GM>
    <J2> 0.0 </J2>
  </planet>

  <metrics>
    <wingarea unit="FT2"> {S_FT2} </wingarea>
    <wingspan unit="FT"> {B_FT} </wingspan>
    <chord unit="FT"> {CBAR_FT} </chord>
    <htailarea unit="FT2"> 0 </htailarea> <htailarm unit="FT"> 0 </htailarm>
    <vtailarea unit="FT2"> 0 </vtailarea> <vtailarm unit="FT"> 0 </vtailarm>
    <!-- Aerodynamic reference point on the CG: the Cm tables are quoted about the CG. -->
    <location name="AERORP" unit="IN"> <x> {CG_X_IN} </x> <y> 0 </y> <z> 0 </z> </location>
    <location name="EYEPOINT" unit="IN"> <x> {CG_X_IN - 100} </x> <y> 0 </y> <z> 10 </z> </location>
    <location name="VRP" unit="IN"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </metrics>

  <mass_balance>
    <ixx unit="SLUG*FT2"> {IXX_SLUGFT2} </ixx>
    <iyy unit="SLUG*FT2"> {IYY_SLUGFT2} </iyy>
    <izz unit="SLUG*FT2"> {IZZ_SLUGFT2} </izz>
    <ixz unit="SLUG*FT2"> 0 </ixz>
    <emptywt unit="LBS"> {empty_lb} </emptywt>
    <location name="CG" unit="IN"> <x> {CG_X_IN} </x> <y> 0 </y> <z> 0 </z> </location>
  </mass_balance>

  <ground_reactions>
{contacts}
  </ground_reactions>

  <propulsion>
    <!-- One buried turbofan, thrust line through the CG (no thrust pitching moment). -->
    <engine file="fw_turbofan">
      <feed> 0 </feed>
      <thruster file="direct">
        <location unit="IN"> <x> {CG_X_IN + 150} </x> <y> 0 </y> <z> 0 </z> </location>
        <orient unit="DEG"> <pitch> 0 </pitch> <roll> 0 </roll> <yaw> 0 </yaw> </orient>
      </thruster>
    </engine>
    <!-- Fuel tank on the CG so that burning fuel would not move it. -->
    <tank type="FUEL" number="0">
      <location unit="IN"> <x> {CG_X_IN} </x> <y> 0 </y> <z> 0 </z> </location>
      <capacity unit="LBS"> {2 * FUEL_LB} </capacity>
      <contents unit="LBS"> {FUEL_LB} </contents>
    </tank>
  </propulsion>

{actuator_xml()}
{aero_xml()}</fdm_config>
"""


def engine_xml() -> str:
    alts = [-10000, 0, 10000, 20000, 30000, 40000]
    rho0 = 0.0023769

    def sigma(h_ft: float) -> float:  # ISA troposphere density ratio
        t = 1 - 6.8756e-6 * min(h_ft, 36089)
        s = t ** 4.2559
        return s if h_ft <= 36089 else s * math.exp(-(h_ft - 36089) / 20806)

    header = "          " + "".join(f"{a:9d}" for a in alts)
    mil = "\n".join(f"     {m:4.1f} " + "".join(f"{sigma(a) ** THRUST_DENSITY_EXP:9.4f}" for a in alts)
                    for m in (0.0, 0.4, 0.8, 1.0))
    idle = "\n".join(f"     {m:4.1f} " + "".join(f"{0.05 * sigma(a) ** THRUST_DENSITY_EXP:9.4f}" for a in alts)
                     for m in (0.0, 0.4, 0.8, 1.0))
    del rho0
    return f"""<?xml version="1.0"?>
<!-- GENERATED by data/aero/make_flying_wing.py.
     Low-bypass dry turbofan, {MIL_THRUST_LB:.0f} lb sea-level static (between the X-45A's F124 and
     an F404 without afterburner). Thrust lapse sigma^{THRUST_DENSITY_EXP}, flat in Mach (ram recovery
     cancelling momentum drag at low bypass ratio): an engineering estimate, sufficient to trim and
     fly level from 250 to 700 ft/s at 5000 ft. -->
<turbine_engine name="fw_turbofan">
  <milthrust> {MIL_THRUST_LB} </milthrust>
  <bypassratio> 0.5 </bypassratio>
  <tsfc> 0.85 </tsfc>
  <idlen1> 30.0 </idlen1>
  <idlen2> 60.0 </idlen2>
  <maxn1> 100.0 </maxn1>
  <maxn2> 100.0 </maxn2>
  <augmented> 0 </augmented>
  <injected> 0 </injected>
  <function name="IdleThrust">
    <description> idle thrust fraction: 5 % of dry thrust, same lapse (estimate) </description>
    <table>
      <independentVar lookup="row">velocities/mach</independentVar>
      <independentVar lookup="column">atmosphere/density-altitude</independentVar>
      <tableData>
{header}
{idle}
      </tableData>
    </table>
  </function>
  <function name="MilThrust">
    <description> dry thrust fraction vs Mach and density altitude: sigma^{THRUST_DENSITY_EXP} (estimate) </description>
    <table>
      <independentVar lookup="row">velocities/mach</independentVar>
      <independentVar lookup="column">atmosphere/density-altitude</independentVar>
      <tableData>
{header}
{mil}
      </tableData>
    </table>
  </function>
</turbine_engine>
"""


DIRECT_XML = """<?xml version="1.0"?>
<!-- Thrust applied directly along the engine axis (no propeller/nozzle model). -->
<direct name="direct">
</direct>
"""


def files() -> dict[Path, str]:
    """Every generated file and its content."""
    return {AIRCRAFT_DIR / "flying_wing.xml": aircraft_xml(),
            AIRCRAFT_DIR / "Engines" / "fw_turbofan.xml": engine_xml(),
            AIRCRAFT_DIR / "Engines" / "direct.xml": DIRECT_XML}


def main() -> None:
    for path, text in files().items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        print(f"wrote {path.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
