id: bad-offsets
joints:
  - {type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: 2*theta1}
  - {type: revolute, variable: theta2, alpha: 0, a: l1, d: 0, theta: theta2}
links:
  - {mass: m1, com: [l1, 0, 0], inertia: 0}
  - {mass: m2, com: [l2, 0, 0], inertia: [[Ixx2, 0.1, 0], [0, Iyy2, 0], [0, 0, Izz2]]}
questions:
  - {id: M, ask: mass_matrix}
