# Mx built from Craig's 3J (frame {2}) instead of 0J: 2Mx = [[m2 + m1/s2^2, 0], [0, m2]]. Mx incorrect with wrong_frame.
problem: craig-6.7-planar-rr
student: mistake-Mx-wrong-frame
answers:
  Mx: [["m2 + m1/sin(theta2)^2", 0], [0, "m2"]]
