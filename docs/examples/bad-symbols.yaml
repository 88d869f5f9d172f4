id: bad-symbols
parameters:
  theta2_dot: {}
  m1: {}
  m2: {}
  l1: {}
  l2: {}
joints:
  - {type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1}
  - {type: revolute, variable: theta2, alpha: 0, a: l1, d: 0, theta: theta2}
links:
  - {mass: m1, com: [l1*t, 0, 0], inertia: 0}
  - {mass: m2, com: [l2, 0, 0], inertia: 0}
questions:
  - {id: M, ask: mass_matrix}
