# The paper's experiment (section 4.2, "Control system validation"), on the MuJoCo test-bed.
# This file and the embedded default (paper_scenario_default(), src/spacehil/runtime/scenario.cpp)
# are the same scenario; tests/io/test_scenario_yaml.cpp checks it field by field.
# Units: SI and radians; degrees only in keys ending in _deg. Every key is optional (a missing key
# takes the value shown here); the schema is listed in src/spacehil/io/scenario_yaml.hpp.
name: paper
description: >-
  The paper's experiment (section 4.2): 100 kg satellite, iiwa 14 from the paper's initial
  configuration to the stated desired end-effector pose, K_v = K_omega = 1, 20 s, on the
  MuJoCo test-bed at 1 kHz

# KUKA LBR iiwa 14 R820: the paper's Table 1 (standard DH) with the Stuerz 2017 dynamics.
robot: iiwa14

satellite:
  mass_kg: 100                      # section 4.2
  inertia_kgm2: [2.83, 6.08, 7.42]  # principal moments about X, Y, Z; products of inertia zero
  # Arm mounting (r_q of eq. 12 and the base rotation) is not stated by the paper. The base at the
  # satellite CoM turned +90 deg about the satellite's y axis puts the initial flange within
  # 11 mm and 6 deg of the stated initial pose (docs/conventions.md).
  r_q_m: [0, 0, 0]
  mount_rotation_deg: [0, 90, 0]    # ZYX [psi_z, theta_y, phi_x]: Ry(+90 deg)

initial:
  # theta_m1..theta_m7 of section 4.2, in the paper's DH convention (KUKA's readings of joints
  # 2, 4, 6 have the opposite sign).
  theta_deg: [-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79]
  # "The satellite CoM is initially placed at the origin of Pi_ine, and the initial attitude of
  # the satellite coincides with the orientation of Pi_ine." Initial velocities are zero.
  r_s_m: [0, 0, 0]
  Theta_s_deg: [0, 0, 0]
  # (The paper states the initial end-effector pose r_ee = [1.057, 0.174, 0.328] m,
  # Theta_ee = [-92.15, -38.26, -86.22] deg; it follows from the joints and the mounting.)

desired:
  # Constant desired end-effector pose in Pi_ine (section 4.1; ZYX Euler angles, eq. 1).
  r_ee_m: [0.948, -0.225, 0.094]
  Theta_ee_deg: [-88.38, -37.27, -56.99]

controller:
  # Eq. 10: K_v and K_omega are identity matrices ("each gain equal to 1"); the outer loop is a
  # P controller (section 5 suggests PI or PID: K_i_*, K_d_*).
  K_v: 1
  K_omega: 1
  K_i_v: 0
  K_i_omega: 0
  K_d_v: 0
  K_d_omega: 0
  orientation_error: euler_zyx      # eq. 10: E(Theta_act) (Theta_des - Theta_act)
  # Eq. 9 is the Moore-Penrose pseudo-inverse; damping acts only when the smallest singular
  # value of J_d drops below dls_epsilon (never along this trajectory's start).
  pseudo_inverse: damped
  dls_epsilon: 0.05
  dls_lambda_max: 0.05
  velocity_limit_fraction: 1.0
  joint_limit_margin_deg: 5
  integral_limit: 0.5

plant:
  derivative_cutoff_hz: 0           # step 2 of section 4.1: plain numerical derivative
  integration_substeps: 1           # step 3: integration of eq. 7 over one period

testbed:
  kind: mujoco                      # the fixed-base iiwa in gravity (section 4.1)
  physics_step_s: 0.0005
  servo_stiffness: 3000
  servo_damping_ratio: 1
  torque_limits: true
  velocity_limits: true
  encoder_noise_std_deg: 0
  encoder_resolution_deg: 0
  torque_noise_std_Nm: 0
  friction: false
  gravity_m_s2: [0, 0, -9.80665]
  base_rotation_deg: [0, 0, 0]      # upright on the floor

faults:
  profile: none                     # an ideal loop; see paper_latency.yaml for the paper's 40 Hz
  command_delay_cycles: 0
  command_delay_jitter_cycles: 0
  drop_probability: 0
  long_iteration_probability: 0
  long_iteration_min_s: 0.05
  long_iteration_max_s: 0.3

output:
  directory: out
  log_every: 1

duration_s: 20                      # "The experiment is set to last 20 s."
control_period_s: 0.001             # 1 kHz (FRI's fastest rate; the paper's loop ran at ~40 Hz)
seed: 1
