id: bad-authoring
title: "Craig Example 6.7, authored with mistakes"
parameters:
  m1: {positive: true}
  m2: {positive: true}
  l1: {positive: true, vary: [0.5, 1.5], step: 0.05}
  l2: {positive: true, vary: {choices: [0.4, 0.6, 0.8]}}
  g: {positive: true}
joints:
  - {type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1}
  - {type: revolute, variable: theta2, alpha: 0, a: l1, d: 0, theta: theta2}
links:
  - {mass: m1, com: [l1, 0, 0], inertia: 0}
  - {mass: m2, com: [l2, 0, 0], inertia: 0}
gravity: [0, -g, 0]
questions:
  - id: G
    ask: gravity_terms
    feedback:
      - {when: {mistake: gravity_sign}, say: "Check g."}
      - {when: {equals: "m2*g", entry: "G[1]"}, say: "Only link 2?"}
  - {id: G_at, ask: gravity_terms, at: {theta1: 0, theta2: 0, g: 9.81}, tolerance: {relative: 0.01, abs: 0.1}}
