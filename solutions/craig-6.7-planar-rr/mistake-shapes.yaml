# Wrong shapes: G with a third (zero) entry, J with the Z0 row of zeros, Mx as 3x3: all three shape_mismatch.
problem: craig-6.7-planar-rr
student: mistake-shapes
answers:
  G: ["(m1 + m2)*l1*g*cos(theta1) + m2*l2*g*cos(theta1 + theta2)", "m2*l2*g*cos(theta1 + theta2)", 0]
  J: [["-l1*sin(theta1) - l2*sin(theta1 + theta2)", "-l2*sin(theta1 + theta2)"], ["l1*cos(theta1) + l2*cos(theta1 + theta2)", "l2*cos(theta1 + theta2)"], [0, 0]]
  Mx: [["m2 + m1*cos(theta1 + theta2)^2/sin(theta2)^2", "m1*sin(theta1 + theta2)*cos(theta1 + theta2)/sin(theta2)^2", 0], ["m1*sin(theta1 + theta2)*cos(theta1 + theta2)/sin(theta2)^2", "m2 + m1*sin(theta1 + theta2)^2/sin(theta2)^2", 0], [0, 0, "m1 + m2"]]
