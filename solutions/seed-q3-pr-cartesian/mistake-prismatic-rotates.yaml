# The course solution's 0Jw = [[0, 0], [0, -1], [1, 0]]: joint 1 is prismatic and adds no angular velocity. Jw and J partial with prismatic_rotates (and nonzero_given).
problem: seed-q3-pr-cartesian
student: mistake-prismatic-rotates
answers:
  Jw: [[0, 0], [0, -1], [1, 0]]
  J: [[0, 0], [0, 0], [1, 0], [0, 0], [0, -1], [1, 0]]
