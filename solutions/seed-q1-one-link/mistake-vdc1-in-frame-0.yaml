# 1vdC1 rotated into {0} (0R1 = Rz(b t + c t^2)) although frame {1} is asked: wd1 correct (Z0 = Z1), vdc1 incorrect with wrong_frame.
problem: seed-q1-one-link
student: mistake-vdc1-in-frame-0
answers:
  wd1: [0, 0, "2*c"]
  vdc1:
    - "-2*(b + 2*c*t)^2*cos(b*t + c*t^2) - 4*c*sin(b*t + c*t^2)"
    - "-2*(b + 2*c*t)^2*sin(b*t + c*t^2) + 4*c*cos(b*t + c*t^2)"
    - 0
