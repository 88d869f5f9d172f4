id: bad-structure
convention: craig
joints:
  - {type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1}
  - {type: Q, variable: theta2, alpha: 90deg, a: l1, d: 0, theta: theta2}
links:
  - {mass: m1, com: [l1, 0], inertia: 0}
gravity: [0, 0, -g]
questions:
  - {id: M, ask: mass_matrx, points: 4}
  - {id: T, ask: transform, from: 3, points: 1}
