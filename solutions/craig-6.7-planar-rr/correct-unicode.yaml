# Correct, in Unicode Greek: θ1, θ₂ for the angles, θ̇1 / θ̇₂ (combining dot) and θ̈₁ / θ̈2 for rates and accelerations: all six questions correct.
problem: craig-6.7-planar-rr
student: correct-unicode
answers:
  M:
    - ["l1^2*(m1 + m2) + m2*l2^2 + 2*m2*l1*l2*cos(θ2)", "m2*l2^2 + m2*l1*l2*cos(θ₂)"]
    - ["m2*l2^2 + m2*l1*l2*cos(θ₂)", "m2*l2^2"]
  V: ["-m2*l1*l2*sin(θ2)*(θ̇₂^2 + 2*θ̇1*θ̇₂)", "m2*l1*l2*sin(θ2)*θ̇1^2"]
  G: ["(m1 + m2)*l1*g*cos(θ1) + m2*l2*g*cos(θ1 + θ2)", "m2*l2*g*cos(θ₁ + θ₂)"]
  tau:
    - "(l1^2*(m1 + m2) + m2*l2^2 + 2*m2*l1*l2*cos(θ2))*θ̈₁ + m2*(l2^2 + l1*l2*cos(θ2))*θ̈2 - m2*l1*l2*sin(θ2)*(θ̇₂^2 + 2*θ̇1*θ̇₂) + (m1 + m2)*l1*g*cos(θ1) + m2*l2*g*cos(θ1 + θ2)"
    - "m2*(l2^2 + l1*l2*cos(θ2))*θ̈₁ + m2*l2^2*θ̈2 + m2*l1*l2*sin(θ2)*θ̇1^2 + m2*l2*g*cos(θ1 + θ2)"
  J: [["-l1*sin(θ1) - l2*sin(θ1 + θ2)", "-l2*sin(θ1 + θ2)"], ["l1*cos(θ1) + l2*cos(θ1 + θ2)", "l2*cos(θ1 + θ2)"]]
  Mx: [["m2 + m1*cos(θ1 + θ2)^2/sin(θ2)^2", "m1*sin(θ1 + θ2)*cos(θ1 + θ2)/sin(θ2)^2"], ["m1*sin(θ1 + θ2)*cos(θ1 + θ2)/sin(θ2)^2", "m2 + m1*sin(θ1 + θ2)^2/sin(θ2)^2"]]
