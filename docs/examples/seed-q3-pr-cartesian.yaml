# EE 368 Assignment #4, Q-3 (transcribed from the course's reference solutions).
#
# "Derive the Cartesian space form of the dynamics for the two-link planar
# manipulator of Q-2 in terms of the base frame. Hint: use the Jacobian written in
# the base frame."
#
# The manipulator is Q-2's PR arm (see seed-q2-pr.yaml for the frame assumptions).
# The solution works with the origin of frame {2} as the Cartesian point, so the
# tool point is left at its default, the origin of {N} = {2}. The Jacobian is 6x2,
# not square, so the Cartesian quantities use its pseudo-inverse J+, as the
# solution does.
id: seed-q3-pr-cartesian
title: "Q-3: PR manipulator, Cartesian-space dynamics in the base frame"
parameters:
  m1: {positive: true}
  m2: {positive: true}
  l1: {positive: true}
  g: {positive: true, sample: [9, 10]}
  Ixx1: {positive: true}
  Iyy1: {positive: true}
  Izz1: {positive: true}
  Ixx2: {positive: true}
  Iyy2: {positive: true}
  Izz2: {positive: true}
joints:
  - {type: prismatic, variable: d1, alpha: 0, a: 0, d: d1, theta: 0}
  - {type: revolute, variable: theta2, alpha: 90deg, a: 0, d: 0, theta: theta2}
links:
  - {mass: m1, com: [0, 0, -l1], inertia: [Ixx1, Iyy1, Izz1]}
  - {mass: m2, com: [0, 0, 0], inertia: [Ixx2, Iyy2, Izz2]}
gravity: [-g, 0, 0]
questions:
  - {id: R01, ask: rotation, from: 1, to: 0, points: 1, title: "0R_1"}
  - {id: R12, ask: rotation, from: 2, to: 1, points: 1, title: "1R_2"}
  - {id: R02, ask: rotation, from: 2, to: 0, points: 1, title: "0R_2"}
  - {id: P02, ask: position, from: 2, to: 0, points: 1, title: "0P_2 (origin of {2} in {0})"}
  - {id: Jv, ask: jacobian, frame: 0, rows: [0, 1, 2], points: 2, title: "linear part 0J_v"}
  - {id: Jw, ask: jacobian, frame: 0, rows: [3, 4, 5], points: 2, title: "angular part 0J_w"}
  - {id: J, ask: jacobian, frame: 0, points: 2, title: "the Jacobian 0J = [0J_v; 0J_w]"}
  - {id: Mx, ask: cartesian_mass_matrix, frame: 0, points: 2, title: "M_x(Theta)"}
  - {id: Vx, ask: cartesian_velocity_terms, frame: 0, points: 2, title: "V_x(Theta, Theta_dot)"}
  - {id: Gx, ask: cartesian_gravity_terms, frame: 0, points: 2, title: "G_x(Theta)"}
