# Correct, derived by hand: M11 = Izz1 + Ixx2 s2^2 + Iyy2 c2^2 + Ixx3 s23^2 + Iyy3 c23^2 + m r^2 of both COMs about Z0, V from the Christoffel symbols of M, G from the COM heights, J0 at the origin of {3}: all four correct.
problem: puma560-arm3
student: correct-hand-derived
answers:
  M:
    - ["Izz1 + Ixx2*sin(theta2)^2 + Iyy2*cos(theta2)^2 + Ixx3*sin(theta2 + theta3)^2 + Iyy3*cos(theta2 + theta3)^2 + m2*((x2c*cos(theta2) - y2c*sin(theta2))^2 + z2c^2) + m3*((a2*cos(theta2) + y3c*sin(theta2 + theta3))^2 + (d3 + z3c)^2)",
       "m2*z2c*(x2c*sin(theta2) + y2c*cos(theta2)) + m3*(d3 + z3c)*(a2*sin(theta2) - y3c*cos(theta2 + theta3))",
       "-m3*y3c*(d3 + z3c)*cos(theta2 + theta3)"]
    - ["m2*z2c*(x2c*sin(theta2) + y2c*cos(theta2)) + m3*(d3 + z3c)*(a2*sin(theta2) - y3c*cos(theta2 + theta3))",
       "Izz2 + Izz3 + m2*(x2c^2 + y2c^2) + m3*(a2^2 + 2*a2*y3c*sin(theta3) + y3c^2)",
       "Izz3 + m3*(y3c^2 + a2*y3c*sin(theta3))"]
    - ["-m3*y3c*(d3 + z3c)*cos(theta2 + theta3)", "Izz3 + m3*(y3c^2 + a2*y3c*sin(theta3))", "Izz3 + m3*y3c^2"]
  V:
    - "2*((Ixx2 - Iyy2)*sin(theta2)*cos(theta2) + (Ixx3 - Iyy3)*sin(theta2 + theta3)*cos(theta2 + theta3) - m2*(x2c*cos(theta2) - y2c*sin(theta2))*(x2c*sin(theta2) + y2c*cos(theta2)) + m3*(a2*cos(theta2) + y3c*sin(theta2 + theta3))*(y3c*cos(theta2 + theta3) - a2*sin(theta2)))*theta1_dot*theta2_dot + 2*((Ixx3 - Iyy3)*sin(theta2 + theta3)*cos(theta2 + theta3) + m3*y3c*cos(theta2 + theta3)*(a2*cos(theta2) + y3c*sin(theta2 + theta3)))*theta1_dot*theta3_dot + 2*m3*y3c*(d3 + z3c)*sin(theta2 + theta3)*theta2_dot*theta3_dot + (m2*z2c*(x2c*cos(theta2) - y2c*sin(theta2)) + m3*(d3 + z3c)*(a2*cos(theta2) + y3c*sin(theta2 + theta3)))*theta2_dot^2 + m3*y3c*(d3 + z3c)*sin(theta2 + theta3)*theta3_dot^2"
    - "-((Ixx2 - Iyy2)*sin(theta2)*cos(theta2) + (Ixx3 - Iyy3)*sin(theta2 + theta3)*cos(theta2 + theta3) - m2*(x2c*cos(theta2) - y2c*sin(theta2))*(x2c*sin(theta2) + y2c*cos(theta2)) + m3*(a2*cos(theta2) + y3c*sin(theta2 + theta3))*(y3c*cos(theta2 + theta3) - a2*sin(theta2)))*theta1_dot^2 + 2*a2*m3*y3c*cos(theta3)*theta2_dot*theta3_dot + a2*m3*y3c*cos(theta3)*theta3_dot^2"
    - "-((Ixx3 - Iyy3)*sin(theta2 + theta3)*cos(theta2 + theta3) + m3*y3c*cos(theta2 + theta3)*(a2*cos(theta2) + y3c*sin(theta2 + theta3)))*theta1_dot^2 - a2*m3*y3c*cos(theta3)*theta2_dot^2"
  G:
    - 0
    - "-g*(m3*a2 + m2*x2c)*cos(theta2) + g*m2*y2c*sin(theta2) - g*m3*y3c*sin(theta2 + theta3)"
    - "-g*m3*y3c*sin(theta2 + theta3)"
  J0:
    - ["-a2*sin(theta1)*cos(theta2) - d3*cos(theta1)", "-a2*cos(theta1)*sin(theta2)", 0]
    - ["a2*cos(theta1)*cos(theta2) - d3*sin(theta1)", "-a2*sin(theta1)*sin(theta2)", 0]
    - [0, "-a2*cos(theta2)", 0]
    - [0, "-sin(theta1)", "-sin(theta1)"]
    - [0, "cos(theta1)", "cos(theta1)"]
    - [1, 0, 0]
