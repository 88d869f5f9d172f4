# Craig Example 6.7's planar RR arm written in the *standard* DH convention
# (rows theta_i, d_i, a_i, alpha_i). In standard DH frame {i} sits at the distal
# end of link i, so the point mass at the end of each link is at the origin of
# its own frame. M, V and G must equal those of craig-6.7-planar-rr.yaml.
id: planar-rr-standard-dh
title: "Planar RR arm in standard DH (Craig 6.7 in the other convention)"
convention: standard
parameters:
  m1: {positive: true}
  m2: {positive: true}
  l1: {positive: true}
  l2: {positive: true}
  g: {positive: true, sample: [9, 10]}
joints:
  - {type: R, variable: theta1, theta: theta1, d: 0, a: l1, alpha: 0}
  - {type: R, variable: theta2, theta: theta2, d: 0, a: l2, alpha: 0}
links:
  - {mass: m1, com: [0, 0, 0], inertia: 0}
  - {mass: m2, com: [0, 0, 0], inertia: 0}
gravity: [0, -g, 0]
questions:
  - {id: M, ask: mass_matrix, points: 4}
  - {id: V, ask: velocity_terms, points: 3}
  - {id: G, ask: gravity_terms, points: 3}
  - {id: T02, ask: transform, from: 2, to: 0, points: 2, title: "0T_2"}
