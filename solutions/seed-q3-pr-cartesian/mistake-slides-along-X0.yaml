# Joint 1 thought to slide along X0 (up) instead of Z0: P02 and Jv incorrect/partial with entries_swapped.
problem: seed-q3-pr-cartesian
student: mistake-slides-along-X0
answers:
  P02: ["d1", 0, 0]
  Jv: [[1, 0], [0, 0], [0, 0]]
