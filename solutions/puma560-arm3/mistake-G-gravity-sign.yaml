# Z0 taken as pointing down (gravity +g Z0): every G entry negated, G incorrect with gravity_sign.
problem: puma560-arm3
student: mistake-G-gravity-sign
answers:
  G: [0, "g*(m3*a2 + m2*x2c)*cos(theta2) - g*m2*y2c*sin(theta2) + g*m3*y3c*sin(theta2 + theta3)", "g*m3*y3c*sin(theta2 + theta3)"]
