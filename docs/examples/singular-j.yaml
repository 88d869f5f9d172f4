id: singular-j
title: "the PR arm of seed-q2-pr: M_x of the angular rows"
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
  - {id: Mx, ask: cartesian_mass_matrix, frame: 0, rows: [3, 4, 5]}
