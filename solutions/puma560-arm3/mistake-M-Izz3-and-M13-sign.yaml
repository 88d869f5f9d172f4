# M22 leaves out Izz3 (link 3 also turns with joint 2): missing_term; M13 = M31 with the wrong sign: sign_flipped. M partial.
problem: puma560-arm3
student: mistake-M-Izz3-and-M13-sign
answers:
  M:
    - ["Izz1 + Ixx2*sin(theta2)^2 + Iyy2*cos(theta2)^2 + Ixx3*sin(theta2 + theta3)^2 + Iyy3*cos(theta2 + theta3)^2 + m2*((x2c*cos(theta2) - y2c*sin(theta2))^2 + z2c^2) + m3*((a2*cos(theta2) + y3c*sin(theta2 + theta3))^2 + (d3 + z3c)^2)",
       "m2*z2c*(x2c*sin(theta2) + y2c*cos(theta2)) + m3*(d3 + z3c)*(a2*sin(theta2) - y3c*cos(theta2 + theta3))",
       "m3*y3c*(d3 + z3c)*cos(theta2 + theta3)"]
    - ["m2*z2c*(x2c*sin(theta2) + y2c*cos(theta2)) + m3*(d3 + z3c)*(a2*sin(theta2) - y3c*cos(theta2 + theta3))",
       "Izz2 + m2*(x2c^2 + y2c^2) + m3*(a2^2 + 2*a2*y3c*sin(theta3) + y3c^2)",
       "Izz3 + m3*(y3c^2 + a2*y3c*sin(theta3))"]
    - ["m3*y3c*(d3 + z3c)*cos(theta2 + theta3)", "Izz3 + m3*(y3c^2 + a2*y3c*sin(theta3))", "Izz3 + m3*y3c^2"]
