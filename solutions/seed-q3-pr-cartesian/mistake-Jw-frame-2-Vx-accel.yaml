# 0Jw written with Z2 = [0, 0, 1] (its own frame {2}): Jw partial with wrong_frame; Vx with the inertial force d1dd in it: contains_accelerations.
problem: seed-q3-pr-cartesian
student: mistake-Jw-frame-2-Vx-accel
answers:
  Jw: [[0, 0], [0, 0], [0, 1]]
  Vx: [0, 0, "(m1 + m2)*d1_ddot", 0, 0, 0]
