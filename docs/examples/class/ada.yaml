problem: craig-6.7-varied
student: ada
answers:
  M: [["0.64*m2 + 1.04*m2*c2 + 0.4225*(m1 + m2)", "0.64*m2 + 0.52*m2*c2"],
      ["0.64*m2 + 0.52*m2*c2", "0.64*m2"]]
  G: ["0.8*m2*g*c12 + 0.65*(m1 + m2)*g*c1", "0.8*m2*g*c12"]
  tau_hold: [18.60, 2.031]
