id: bad-yaml
joints:
  - {type: R, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1
links: []
