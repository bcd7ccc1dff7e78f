# Investigation (issue 11, item 5): at 600 ft/s, with what input scaling and activation
# potential do the hidden units leave their linear range and learn a function, and does
# that track better than the adaptive bias of the shipped a = 0.001?  The scale
# multiplies z, y_c, y_c_dot and u_ad (rad -> x57.3 = deg, x573, x5730); bias and ||Z||
# stay 1.  Other NN gains as shipped (gamma = 10, K_z = 0).  Run with --logs: the hidden
# layer's slope variation is in each case's summary.json under assumptions.
description: "Hidden layer at 600 ft/s: activation potential x input scaling"
base: {augmented: flying_wing_600_augmented}
cases:
  - {nn.activation_potential: 0.001, nn.input_scale.z: 1.0, nn.input_scale.y_c: 1.0, nn.input_scale.y_c_dot: 1.0, nn.input_scale.u_ad: 1.0}
  - {nn.activation_potential: 1.0, nn.input_scale.z: 1.0, nn.input_scale.y_c: 1.0, nn.input_scale.y_c_dot: 1.0, nn.input_scale.u_ad: 1.0}
  - {nn.activation_potential: 1.0, nn.input_scale.z: 57.3, nn.input_scale.y_c: 57.3, nn.input_scale.y_c_dot: 57.3, nn.input_scale.u_ad: 57.3}
  - {nn.activation_potential: 1.0, nn.input_scale.z: 573.0, nn.input_scale.y_c: 573.0, nn.input_scale.y_c_dot: 573.0, nn.input_scale.u_ad: 573.0}
  - {nn.activation_potential: 1.0, nn.input_scale.z: 5730.0, nn.input_scale.y_c: 5730.0, nn.input_scale.y_c_dot: 5730.0, nn.input_scale.u_ad: 5730.0}
  - {nn.activation_potential: 10.0, nn.input_scale.z: 1.0, nn.input_scale.y_c: 1.0, nn.input_scale.y_c_dot: 1.0, nn.input_scale.u_ad: 1.0}
  - {nn.activation_potential: 10.0, nn.input_scale.z: 57.3, nn.input_scale.y_c: 57.3, nn.input_scale.y_c_dot: 57.3, nn.input_scale.u_ad: 57.3}
  - {nn.activation_potential: 10.0, nn.input_scale.z: 573.0, nn.input_scale.y_c: 573.0, nn.input_scale.y_c_dot: 573.0, nn.input_scale.u_ad: 573.0}
  - {nn.activation_potential: 1.0, nn.input_scale.z: 57.3, nn.input_scale.y_c: 57.3, nn.input_scale.y_c_dot: 57.3, nn.input_scale.u_ad: 57.3, nn.w1_init_scale: 1.0}
  - {nn.activation_potential: 1.0, nn.input_scale.z: 573.0, nn.input_scale.y_c: 573.0, nn.input_scale.y_c_dot: 573.0, nn.input_scale.u_ad: 573.0, nn.w1_init_scale: 1.0}
  - {nn.activation_potential: 1.0, nn.input_scale.z: 57.3, nn.input_scale.y_c: 57.3, nn.input_scale.y_c_dot: 57.3, nn.input_scale.u_ad: 57.3, nn.hidden_neurons: 20}
  - {nn.activation_potential: 1.0, nn.input_scale.z: 573.0, nn.input_scale.y_c: 573.0, nn.input_scale.y_c_dot: 573.0, nn.input_scale.u_ad: 573.0, nn.gamma1: 100.0}
