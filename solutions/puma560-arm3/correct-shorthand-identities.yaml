# Correct, in Craig shorthand (c2, s23, c23, ...) with sin^2 = 1 - cos^2 rewrites in M11, c23 multiplied out in M12, rates spelled thetadot1 / dtheta2 / theta3dot: all four correct.
problem: puma560-arm3
student: correct-shorthand-identities
answers:
  M:
    - ["Izz1 + Iyy2 + (Ixx2 - Iyy2)*s2^2 + Iyy3 + (Ixx3 - Iyy3)*(1 - c23^2) + m2*(x2c^2*c2^2 - 2*x2c*y2c*s2*c2 + y2c^2*(1 - c2^2) + z2c^2) + m3*(a2^2*(1 - s2^2) + 2*a2*y3c*c2*s23 + y3c^2*s23^2 + (d3 + z3c)^2)",
       "m2*z2c*(x2c*s2 + y2c*c2) + m3*(d3 + z3c)*(a2*s2 - y3c*(c2*c3 - s2*s3))",
       "-m3*y3c*(d3 + z3c)*(c2*c3 - s2*s3)"]
    - ["m2*z2c*(x2c*s2 + y2c*c2) + m3*(d3 + z3c)*(a2*s2 - y3c*c23)",
       "Izz2 + Izz3 + m2*x2c^2 + m2*y2c^2 + m3*a2^2 + 2*m3*a2*y3c*s3 + m3*y3c^2",
       "Izz3 + m3*y3c^2 + m3*a2*y3c*s3"]
    - ["-m3*y3c*(d3 + z3c)*c23", "Izz3 + m3*y3c^2 + m3*a2*y3c*s3", "Izz3 + m3*y3c^2"]
  V:
    - "2*((Ixx2 - Iyy2)*s2*c2 + (Ixx3 - Iyy3)*s23*c23 - m2*(x2c*c2 - y2c*s2)*(x2c*s2 + y2c*c2) + m3*(a2*c2 + y3c*s23)*(y3c*c23 - a2*s2))*thetadot1*dtheta2 + 2*((Ixx3 - Iyy3)*s23*c23 + m3*y3c*c23*(a2*c2 + y3c*s23))*thetadot1*theta3dot + 2*m3*y3c*(d3 + z3c)*s23*dtheta2*theta3dot + (m2*z2c*(x2c*c2 - y2c*s2) + m3*(d3 + z3c)*(a2*c2 + y3c*s23))*dtheta2^2 + m3*y3c*(d3 + z3c)*s23*theta3dot^2"
    - "-((Ixx2 - Iyy2)*s2*c2 + (Ixx3 - Iyy3)*s23*c23 - m2*(x2c*c2 - y2c*s2)*(x2c*s2 + y2c*c2) + m3*(a2*c2 + y3c*s23)*(y3c*c23 - a2*s2))*thetadot1^2 + a2*m3*y3c*c3*(2*dtheta2*theta3dot + theta3dot^2)"
    - "-((Ixx3 - Iyy3)*s23*c23 + m3*y3c*c23*(a2*c2 + y3c*s23))*thetadot1^2 - a2*m3*y3c*c3*dtheta2^2"
  G: [0, "-g*(m3*a2 + m2*x2c)*c2 + g*m2*y2c*s2 - g*m3*y3c*(s2*c3 + c2*s3)", "-g*m3*y3c*s23"]
  J0: "Matrix([[-a2*s1*c2 - d3*c1, -a2*c1*s2, 0], [a2*c1*c2 - d3*s1, -a2*s1*s2, 0], [0, -a2*c2, 0], [0, -s1, -s1], [0, c1, c1], [1, 0, 0]])"
