# Craig's eq. 5.66 3J = [[l1 s2, 0], [l1 c2 + l2, l2]] (the Jacobian in the hand frame {2}) given for 0J: J incorrect with wrong_frame.
problem: craig-6.7-planar-rr
student: mistake-J-wrong-frame
answers:
  J: [["l1*sin(theta2)", 0], ["l1*cos(theta2) + l2", "l2"]]
