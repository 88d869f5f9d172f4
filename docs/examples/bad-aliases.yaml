id: bad-aliases
parameters:
  b: {}
  l1: {}
aliases: {B: b, L: l2, b: l1}
joints:
  - {type: R, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1}
links:
  - {mass: 1, com: [l1, 0, 0], inertia: 0}
trajectory: {theta1: b*t}
questions:
  - {id: w1, ask: angular_velocity, link: 1, frame: 1}
