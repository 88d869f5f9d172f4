# EE 368 Assignment #4, Q-2 (transcribed from the course's reference solutions).
#
# "Derive the equations of motion for the PR manipulator shown in Fig. Q-2. Neglect
# friction, but include gravity. (Here, X0 is upward.) The inertia tensors of the
# links are diagonal, with moments Ixx1, Iyy1, Izz1 and Ixx2, Iyy2, Izz2. The
# centers of mass for the links are given by 1P_C1 = [0 0 -l1]^T and
# 1P_C2 = [0 0 0]^T."
#
# Frames reconstructed from the DH table and rotation matrices of the Q-3 solution
# (the figure is missing):
# - joint 1 slides along Z0 = Z1, which is horizontal since X0 points up;
# - joint 2 turns about Z2 = -Y0 (alpha1 = 90deg), also horizontal;
# - the origins of {1} and {2} coincide (a1 = 0, d2 = 0), so the document's
#   "1P_C2 = 0" puts link 2's centre of mass on joint 2's axis whether it is read
#   in frame {1} or {2};
# - gravity is -g along X0.
id: seed-q2-pr
title: "Q-2: PR manipulator, equations of motion with gravity"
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
  - {id: M, ask: mass_matrix, points: 4, title: "mass matrix M(Theta)"}
  - {id: V, ask: velocity_terms, points: 3, title: "centrifugal and Coriolis terms V(Theta, Theta_dot)"}
  - {id: G, ask: gravity_terms, points: 3, title: "gravity terms G(Theta)"}
