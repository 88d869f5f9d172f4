# Correct, in Unicode (θ1, θ2, θ̇1, θ̇2) with M as a "Matrix([[...]])" string: M, V, G correct.
problem: planar-rr-standard-dh
student: correct-unicode
answers:
  M: "Matrix([[(m1 + m2)*l1^2 + m2*l2^2 + 2*m2*l1*l2*cos(θ2), m2*(l2^2 + l1*l2*cos(θ2))], [m2*(l2^2 + l1*l2*cos(θ2)), m2*l2^2]])"
  V: ["-m2*l1*l2*sin(θ2)*(θ̇2^2 + 2*θ̇1*θ̇2)", "m2*l1*l2*sin(θ2)*θ̇1^2"]
  G: ["g*((m1 + m2)*l1*cos(θ1) + m2*l2*cos(θ1 + θ2))", "g*m2*l2*cos(θ1 + θ2)"]
