id: one-row-modified
parameters:
  alpha0: {}
  a0: {}
  d1: {}
joints:
  - {type: R, variable: theta1, alpha: alpha0, a: a0, d: d1, theta: theta1}
links:
  - {mass: 0, com: [0, 0, 0], inertia: 0}
questions:
  - {id: T01, ask: transform, from: 1, to: 0}
