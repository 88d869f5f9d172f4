# Uniform-rod habit: centre of mass taken at l/2 instead of at the link end, so G2 is halved: G incorrect, G2 constant_factor.
problem: craig-6.7-planar-rr
student: mistake-G-half-length
answers:
  G: ["(m1/2 + m2)*l1*g*cos(theta1) + m2*l2*g*cos(theta1 + theta2)/2", "m2*l2*g*cos(theta1 + theta2)/2"]
