# Craig, Introduction to Robotics, Example 6.7: the planar RR arm with its mass
# concentrated at the distal end of each link (point masses m1, m2), link lengths
# l1, l2, gravity acting in -Y0. Craig gives the closed form (eqs. 6.60 and after):
#   M = [[l2^2 m2 + 2 l1 l2 m2 c2 + l1^2 (m1 + m2), l2^2 m2 + l1 l2 m2 c2],
#        [l2^2 m2 + l1 l2 m2 c2,                    l2^2 m2             ]]
#   V = [-m2 l1 l2 s2 theta2_dot^2 - 2 m2 l1 l2 s2 theta1_dot theta2_dot,
#         m2 l1 l2 s2 theta1_dot^2]
#   G = [m2 l2 g c12 + (m1 + m2) l1 g c1, m2 l2 g c12]
# The tool point is the tip of link 2; the planar Jacobian and the Cartesian mass
# matrix use the task subspace of rows 0 and 1 (X0, Y0).
id: craig-6.7-planar-rr
title: "Craig Example 6.7: planar RR arm, point masses at the link ends"
parameters:
  m1: {positive: true}
  m2: {positive: true}
  l1: {positive: true}
  l2: {positive: true}
  g: {positive: true, sample: [9, 10]}
joints:
  - {type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1}
  - {type: revolute, variable: theta2, alpha: 0, a: l1, d: 0, theta: theta2}
links:
  - {mass: m1, com: [l1, 0, 0], inertia: 0}
  - {mass: m2, com: [l2, 0, 0], inertia: 0}
gravity: [0, -g, 0]
tool: {position: [l2, 0, 0]}
questions:
  - {id: M, ask: mass_matrix, points: 4}
  - {id: V, ask: velocity_terms, points: 3}
  - {id: G, ask: gravity_terms, points: 3}
  - {id: tau, ask: joint_torques, points: 2}
  - {id: J, ask: jacobian, frame: 0, rows: [0, 1], points: 2, title: "planar Jacobian 0J (rows X0, Y0)"}
  - {id: Mx, ask: cartesian_mass_matrix, frame: 0, rows: [0, 1], points: 2}
