problem: craig-6.7-varied
student: bob
answers:
  M: [["0.36*m2 + 0.66*m2*c2 + 0.3025*(m1 + m2)", "0.36*m2 + 0.33*m2*c2"],
      ["0.36*m2 + 0.33*m2*c2", "0.36*m2"]]
  G: ["-(0.6*m2*g*c12 + 0.55*(m1 + m2)*g*c1)", "-0.6*m2*g*c12"]
  tau_hold: [15.5, 1.523]
