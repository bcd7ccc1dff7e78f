# Plant mapping of the stock JSBSim A-4 (jsbsim wheel, aircraft/A4/A4.xml, unchanged).
# A scenario fragment: full scenarios `extends: aircraft/a4.yaml` and add controller, command, ...
# Every number below is read off the model XML or is a bench choice said as such.
# Measured trims and derivatives: docs/jsbsim_aircraft.md.
plant:
  type: jsbsim
  model: A4
  trim:
    speed_fps: 300.0      # the paper's design point (scenarios override it, e.g. 600)
    altitude_ft: 5000.0   # the paper's altitude
  # No augmentation to bypass: the pitch channel is stick + trim, clipped to [-1, 1], then the
  # surface scale; nothing to set before trim.
  controls:
    elevator:
      unit: rad                        # u = elevator surface deviation from trim, rad (+ = nose down)
      property: fcs/elevator-cmd-norm  # the stick input of the pitch channel
      # "Elevator Control" is an aerosurface_scale of fcs/pitch-trim-sum (= stick + trim, clipped to
      # [-1, 1]) onto range [-0.35, +0.30] rad, zero-centred: 0.35 rad per norm below 0, 0.30 above.
      # The map is its inverse, surface rad -> norm, with the kink at 0.
      map: [[-0.35, -1.0], [0.0, 0.0], [0.30, 1.0]]
      position: {property: fcs/elevator-pos-rad, scale: 1.0}   # what the aero tables read
      limits: [-0.35, 0.30]            # the surface's full travel (the clip of the trim sum)
      # The model has no actuator at all (the surface follows the stick instantly), so the bench
      # actuator is the only one: the same UCAV-class second-order actuator as the flying wing's
      # defaults (bench/config/flying_wing.py: 50 rad/s, 0.7, 80 deg/s), so the A-4 runs differ
      # from the flying wing's by the airframe, not by the actuator.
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
    throttle_norm: {property: fcs/throttle-pos-norm}
  departure:
    # CL peaks at alpha 0.26 rad (15 deg) and its table ends at -0.20 / 0.60 rad (-11.5 / 34 deg):
    # 25 deg lets a stall show in the log but stops well before the table runs out.
    alpha: {property: aero/alpha-deg, min: -10.0, max: 25.0}
    q: {property: velocities/q-rad_sec, min: -1.0471975511965976, max: 1.0471975511965976}  # 60 deg/s
    altitude_loss: {property: position/h-sl-ft, min: -2000.0, relative_to_trim: true}       # ft
