id: bad-variable-use
joints:
  - {type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1}
  - {type: revolute, variable: theta2, alpha: 0, a: l1, d: 0, theta: theta2 + theta1}
links:
  - {mass: m1, com: [l1*cos(theta1), 0, 0], inertia: 0}
  - {mass: m2, com: [l2, 0, 0], inertia: 0}
trajectory: {theta1: w*t}
gravity: [0, -g*t, 0]
questions:
  - {id: M, ask: mass_matrix}
