problem: seed-q2-pr
student: s1
answers:
  M: [["m1 + m2", 0], [0, Izz2]]
  V: [0, 0]
  G: [0, 0]
---
problem: seed-q1-one-link
student: s1
answers:
  wd1: [0, 0, 2*c]
