id: one-row-standard
convention: standard
parameters:
  alpha1: {}
  a1: {}
  d1: {}
joints:
  - {type: R, variable: theta1, theta: theta1, d: d1, a: a1, alpha: alpha1}
links:
  - {mass: 0, com: [0, 0, 0], inertia: 0}
questions:
  - {id: T01, ask: transform, from: 1, to: 0}
