# The Jacobian computed in frame {1} and not rotated by 0R1 = Rz(th1): J0 incorrect with wrong_frame.
problem: puma560-arm3
student: mistake-J0-in-frame-1
answers:
  J0: [["-d3", "-a2*sin(theta2)", 0], ["a2*cos(theta2)", 0, 0], [0, "-a2*cos(theta2)", 0], [0, 0, 0], [0, 1, 1], [1, 0, 0]]
