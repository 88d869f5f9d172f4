id: bad-latin1
parameters:
  g: {}
joints:
  - {type: R, variable: theta1, alpha: 90°, a: 0, d: 0, theta: theta1}
