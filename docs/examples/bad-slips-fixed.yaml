id: bad-slips-fixed
parameters:
  l1: {positive: true}
  l2: {positive: true}
joints:
  - {type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1}
  - {type: revolute, variable: theta2, alpha: -90deg, a: l1, d: 0, theta: theta2 + 90deg}
  - {type: prismatic, variable: d3, alpha: 0, a: L2, d: d3, theta: 0}
links:
  - {mass: 1, com: [0, 0, 0], inertia: 0}
  - {mass: 1, com: [0, 0, 0], inertia: 0}
  - {mass: 1, com: [0, 0, 0], inertia: 0}
questions:
  - {id: M, ask: mass_matrix}
