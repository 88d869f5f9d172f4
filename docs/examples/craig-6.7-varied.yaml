# Craig, Example 6.7 (the planar RR arm with point masses at the link ends), in a
# version of its own for each student: l1 and l2 vary. One numeric question asks for
# the torques that hold the arm still at a pose; two feedback rules answer anticipated
# mistakes; two tests check the key before release (robograde verify).
id: craig-6.7-varied
title: "Craig Example 6.7 with your own link lengths"
parameters:
  m1: {positive: true}
  m2: {positive: true}
  l1: {positive: true, vary: [0.5, 1.5], step: 0.05}
  l2: {positive: true, vary: {choices: [0.4, 0.6, 0.8]}}
  g: {positive: true, sample: [9, 10]}
joints:
  - {type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1}
  - {type: revolute, variable: theta2, alpha: 0, a: l1, d: 0, theta: theta2}
links:
  - {mass: m1, com: [l1, 0, 0], inertia: 0}
  - {mass: m2, com: [l2, 0, 0], inertia: 0}
gravity: [0, -g, 0]
tool: {position: [l2, 0, 0]}
questions:
  - id: M
    ask: mass_matrix
    points: 4
    feedback:
      - when: {equals: "m2*l2^2", entry: "M[1,1]"}
        say: "M[1,1] is the inertia about joint 1 of both links, not only of link 2."
  - id: G
    ask: gravity_terms
    points: 3
    feedback:
      - when: {mistake: gravity_sign}
        say: "Check the direction of g in frame {0}: Y0 points up, so gravity is -g along Y0."
        credit: 0.5
  - id: tau_hold
    ask: joint_torques
    title: "the torques that hold the arm still"
    points: 2
    at: {theta1: 30deg, theta2: 45deg, theta1_dot: 0, theta2_dot: 0, theta1_ddot: 0, theta2_ddot: 0,
         m1: 2, m2: 1, g: 9.81}
    sigfigs: 3
tests:
  - name: Craig's closed forms
    answers:
      M: [["l2^2*m2 + 2*l1*l2*m2*c2 + l1^2*(m1 + m2)", "l2^2*m2 + l1*l2*m2*c2"],
          ["l2^2*m2 + l1*l2*m2*c2", "l2^2*m2"]]
      G: ["m2*l2*g*c12 + (m1 + m2)*l1*g*c1", "m2*l2*g*c12"]
    expect: {M: correct, G: correct, tau_hold: missing}
    score: 7
  - name: gravity upside down
    answers:
      G: ["-(m2*l2*g*c12 + (m1 + m2)*l1*g*c1)", "-m2*l2*g*c12"]
    expect:
      G: {status: incorrect, mistakes: [gravity_sign], says: "direction of g"}
