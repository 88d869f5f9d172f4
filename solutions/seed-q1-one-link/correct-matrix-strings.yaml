# Correct, as "Matrix([...])" and "[...]" strings, the centripetal term as -r*thd^2 with r = 2 and thd = d/dt(b t + c t^2): both correct.
problem: seed-q1-one-link
student: correct-matrix-strings
answers:
  wd1: "Matrix([0, 0, 2*c])"
  vdc1: "[-2*(b + 2*c*t)**2, 2*(2*c), 0]"
