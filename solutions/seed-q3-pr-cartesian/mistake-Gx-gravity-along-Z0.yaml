# Z0 taken as up: G = [(m1+m2) g, 0], so Gx = J+^T G = [0, 0, (m1+m2) g, 0, 0, 0]. Gx partial with gravity_direction.
problem: seed-q3-pr-cartesian
student: mistake-Gx-gravity-along-Z0
answers:
  Gx: [0, 0, "(m1 + m2)*g", 0, 0, 0]
