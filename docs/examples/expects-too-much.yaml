problem: craig-6.7-varied
tests:
  - name: expects too much
    answers:
      G: ["-(m2*l2*g*c12 + (m1 + m2)*l1*g*c1)", "-m2*l2*g*c12"]
    expect: {G: correct}
