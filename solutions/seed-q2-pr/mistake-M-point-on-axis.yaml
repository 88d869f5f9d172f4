# "Link 2's COM is on its axis, so it has no rotational kinetic energy": M22 = 0, M partial with zero_given.
problem: seed-q2-pr
student: mistake-M-point-on-axis
answers:
  M: [["m1 + m2", 0], [0, 0]]
