# Plant mapping of the stock JSBSim F-16 (jsbsim wheel, aircraft/f16/f16.xml, unchanged).
# A scenario fragment: full scenarios `extends: aircraft/f16.yaml` and add controller, command, ...
# Every number below is read off the model XML (line numbers of jsbsim 1.3.3) or is a bench choice
# said as such. Measured trims and derivatives: docs/jsbsim_aircraft.md.
plant:
  type: jsbsim
  model: f16
  trim:
    speed_fps: 300.0      # the paper's design point (scenarios override it, e.g. 600)
    altitude_ft: 5000.0   # the paper's altitude
  set_before_trim:
    # The model's own switch (f16.xml, "fcs/pitch-scheduler-switch"): with 1 the stick + trim sum
    # (clipped to [-1, 0.44]) goes straight to the elevator's kinematic, bypassing the g/q-command
    # PID, the alpha limiter and the alpha-scheduled gain: the bench controller flies the surface.
    fcs/fbw-override: 1
  controls:
    elevator:
      unit: rad                        # u = elevator surface deviation from trim, rad (+ = nose down)
      property: fcs/elevator-cmd-norm  # the stick input of the pitch channel
      # fcs/elevator-pos-rad = 0.436 * fcs/elevator-pos-norm (aerosurface_scale, range +-0.436 rad)
      # and the norm position follows (stick + trim) through the kinematic: 1/0.436 norm per rad.
      scale: 2.293577981651376
      position: {property: fcs/elevator-pos-rad, scale: 1.0}   # what the aero tables read
      # The model clips stick + trim to [-1, 0.44] ("fcs/elevator-cmd-limiter"): surface travel
      # [-0.436, 0.44 * 0.436] rad. The bench actuator stops there too (no wind-up behind the clip).
      limits: [-0.436, 0.19184]
      # Bench actuator in front of the model's kinematic (0.3 s per full travel = 167 deg/s, which
      # stays in series and is faster, so it rarely binds). The same UCAV-class second-order actuator
      # as the flying wing's defaults (bench/config/flying_wing.py: 50 rad/s, 0.7, 80 deg/s), so
      # the F-16 runs differ from the flying wing's by the airframe, not by the actuator.
      actuator:
        type: second_order
        wn_rad_s: 50.0
        zeta: 0.7
        rate_limit_per_s: 1.3962634015954636   # 80 deg/s in rad/s
  states:
    alpha_rad: {property: aero/alpha-rad}         # x0 = alpha - alpha_trim, rad
    q_rad_s: {property: velocities/q-rad_sec}     # x1 = q - q_trim (q_trim = 0), rad/s
  outputs:
    alpha:
      of: {alpha_rad: 1.0}                        # y = alpha - alpha_trim
      label: "alpha - alpha_trim [rad]"
      display_label: "alpha - alpha_trim [deg]"
      display_scale: 57.29577951308232            # deg per rad
  channels:
    alpha_deg: {property: aero/alpha-deg}
    q_deg_s: {property: velocities/q-rad_sec, scale: 57.29577951308232}
    theta_deg: {property: attitude/theta-deg}
    V_fps: {property: velocities/vt-fps}
    altitude_ft: {property: position/h-sl-ft}
    mach: {property: velocities/mach}
    qbar_psf: {property: aero/qbar-psf}
    elevator_pos_deg: {property: fcs/elevator-pos-deg}
    # Leading-edge flap: the aero reads fcs/lef-pos-rad, which switches 0 -> 15 deg the instant alpha
    # exceeds 5 deg (gear up, Mach < 0.9): a step in lift and pitching moment worth logging.
    lef_pos_deg: {property: fcs/lef-pos-rad, scale: 57.29577951308232}
    throttle_norm: {property: fcs/throttle-pos-norm}
  departure:
    # The aero tables span alpha -10..45 deg; the real F-16 limits alpha near 25 deg (its limiter is
    # bypassed here), so a run past 25 deg has left the envelope the aircraft is flown in.
    alpha: {property: aero/alpha-deg, min: -10.0, max: 25.0}
    q: {property: velocities/q-rad_sec, min: -1.0471975511965976, max: 1.0471975511965976}  # 60 deg/s
    altitude_loss: {property: position/h-sl-ft, min: -2000.0, relative_to_trim: true}       # ft
