id: bad-values
parameters:
  l1: {positive: true, sample: [-1, 1]}
  t: {}
joints:
  - {type: P, variable: d1, alpha: 0, a: d1, d: 0.5, theta: 0}
  - {type: R, variable: theta2, alpha: 90deg, a: 10deg, d: 0, theta: theta2 - 90deg}
links:
  - {mass: "m1 m2", com: [0, 0, -l1], inertia: [Ixx1, Iyy1, Izz1]}
  - {mass: m2, com: [0, 0, 0], inertia: [Ixx2, Iyy2, Izz2], colour: red}
questions:
  - {id: w2, ask: angular_velocity, link: 2, frame: 0, rows: [0, 1]}
  - {id: J, ask: jacobian, frame: 0, rows: [0, 6]}
  - {id: J, ask: jacobian, points: -1}
