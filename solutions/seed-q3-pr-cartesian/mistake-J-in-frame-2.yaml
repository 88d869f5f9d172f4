# The Jacobian written in frame {2} (2J: Z2 = [0, 0, 1] in its own frame, Z0 = [s2, c2, 0] in {2}): J incorrect with wrong_frame.
problem: seed-q3-pr-cartesian
student: mistake-J-in-frame-2
answers:
  J: [["sin(theta2)", 0], ["cos(theta2)", 0], [0, 0], [0, 0], [0, 0], [0, 1]]
