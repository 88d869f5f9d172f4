# The small sideways COM offset y2c of the upper arm ignored in G2 (g m2 y2c s2 dropped): G partial with missing_term.
problem: puma560-arm3
student: mistake-G-missing-y2c
answers:
  G: [0, "-g*(m3*a2 + m2*x2c)*cos(theta2) - g*m3*y3c*sin(theta2 + theta3)", "-g*m3*y3c*sin(theta2 + theta3)"]
