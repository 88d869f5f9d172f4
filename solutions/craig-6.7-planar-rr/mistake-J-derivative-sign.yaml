# d/dtheta cos = +sin: the X0 row of J has the wrong sign, the Y0 row is right. J partial with sign_flipped.
problem: craig-6.7-planar-rr
student: mistake-J-derivative-sign
answers:
  J: [["l1*sin(theta1) + l2*sin(theta1 + theta2)", "l2*sin(theta1 + theta2)"], ["l1*cos(theta1) + l2*cos(theta1 + theta2)", "l2*cos(theta1 + theta2)"]]
