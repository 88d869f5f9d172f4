# V written with the opposite sign (moved across tau = M qdd + V + G): sign_flipped; G right but with M3, Y3C for m3, y3c: correct, symbol_case.
problem: puma560-arm3
student: mistake-V-sign-G-case
answers:
  V:
    - "-2*((Ixx2 - Iyy2)*sin(theta2)*cos(theta2) + (Ixx3 - Iyy3)*sin(theta2 + theta3)*cos(theta2 + theta3) - m2*(x2c*cos(theta2) - y2c*sin(theta2))*(x2c*sin(theta2) + y2c*cos(theta2)) + m3*(a2*cos(theta2) + y3c*sin(theta2 + theta3))*(y3c*cos(theta2 + theta3) - a2*sin(theta2)))*theta1_dot*theta2_dot - 2*((Ixx3 - Iyy3)*sin(theta2 + theta3)*cos(theta2 + theta3) + m3*y3c*cos(theta2 + theta3)*(a2*cos(theta2) + y3c*sin(theta2 + theta3)))*theta1_dot*theta3_dot - 2*m3*y3c*(d3 + z3c)*sin(theta2 + theta3)*theta2_dot*theta3_dot - (m2*z2c*(x2c*cos(theta2) - y2c*sin(theta2)) + m3*(d3 + z3c)*(a2*cos(theta2) + y3c*sin(theta2 + theta3)))*theta2_dot^2 - m3*y3c*(d3 + z3c)*sin(theta2 + theta3)*theta3_dot^2"
    - "((Ixx2 - Iyy2)*sin(theta2)*cos(theta2) + (Ixx3 - Iyy3)*sin(theta2 + theta3)*cos(theta2 + theta3) - m2*(x2c*cos(theta2) - y2c*sin(theta2))*(x2c*sin(theta2) + y2c*cos(theta2)) + m3*(a2*cos(theta2) + y3c*sin(theta2 + theta3))*(y3c*cos(theta2 + theta3) - a2*sin(theta2)))*theta1_dot^2 - 2*a2*m3*y3c*cos(theta3)*theta2_dot*theta3_dot - a2*m3*y3c*cos(theta3)*theta3_dot^2"
    - "((Ixx3 - Iyy3)*sin(theta2 + theta3)*cos(theta2 + theta3) + m3*y3c*cos(theta2 + theta3)*(a2*cos(theta2) + y3c*sin(theta2 + theta3)))*theta1_dot^2 + a2*m3*y3c*cos(theta3)*theta2_dot^2"
  G: [0, "-g*(M3*a2 + m2*x2c)*cos(theta2) + g*m2*y2c*sin(theta2) - g*M3*Y3C*sin(theta2 + theta3)", "-g*M3*Y3C*sin(theta2 + theta3)"]
