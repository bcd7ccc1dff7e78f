# Investigation (issue 5), what the paper does not state about the NN: the units of its
# inputs (rad, or x57.3 = degrees for z, y_c, y_c_dot and u_ad), the activation potential
# a (Table 2: 0.001) and the smoothing of the sign term of Eq. (31) with the paper's
# K_z = 1, at both speeds.  Other NN gains as shipped (gamma = 10).
description: "NN inputs and sign-term smoothing (paper silent): 300 and 600 ft/s"
base: {augmented: flying_wing_300_augmented}
cases:
  - {plant.speed_fps: 300, nn.input_scale.z: 1.0, nn.input_scale.y_c: 1.0, nn.input_scale.y_c_dot: 1.0, nn.input_scale.u_ad: 1.0, nn.activation_potential: 0.001}
  - {plant.speed_fps: 300, nn.input_scale.z: 57.3, nn.input_scale.y_c: 57.3, nn.input_scale.y_c_dot: 57.3, nn.input_scale.u_ad: 57.3, nn.activation_potential: 0.001}
  - {plant.speed_fps: 300, nn.input_scale.z: 57.3, nn.input_scale.y_c: 57.3, nn.input_scale.y_c_dot: 57.3, nn.input_scale.u_ad: 57.3, nn.activation_potential: 1.0}
  - {plant.speed_fps: 600, nn.input_scale.z: 1.0, nn.input_scale.y_c: 1.0, nn.input_scale.y_c_dot: 1.0, nn.input_scale.u_ad: 1.0, nn.activation_potential: 0.001}
  - {plant.speed_fps: 600, nn.input_scale.z: 57.3, nn.input_scale.y_c: 57.3, nn.input_scale.y_c_dot: 57.3, nn.input_scale.u_ad: 57.3, nn.activation_potential: 0.001}
  - {plant.speed_fps: 600, nn.input_scale.z: 57.3, nn.input_scale.y_c: 57.3, nn.input_scale.y_c_dot: 57.3, nn.input_scale.u_ad: 57.3, nn.activation_potential: 1.0}
  - {plant.speed_fps: 300, nn.k_z: 1.0, nn.zeta_epsilon: 0.0}
  - {plant.speed_fps: 300, nn.k_z: 1.0, nn.zeta_epsilon: 0.001}
  - {plant.speed_fps: 300, nn.k_z: 1.0, nn.zeta_epsilon: 0.01}
  - {plant.speed_fps: 300, nn.k_z: 1.0, nn.zeta_epsilon: 0.1}
  - {plant.speed_fps: 600, nn.k_z: 1.0, nn.zeta_epsilon: 0.0}
  - {plant.speed_fps: 600, nn.k_z: 1.0, nn.zeta_epsilon: 0.001}
  - {plant.speed_fps: 600, nn.k_z: 1.0, nn.zeta_epsilon: 0.01}
  - {plant.speed_fps: 600, nn.k_z: 1.0, nn.zeta_epsilon: 0.1}
