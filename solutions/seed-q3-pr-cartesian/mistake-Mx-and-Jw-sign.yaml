# Mx with m1 only in the Z0 slot (missing_term), and 0Z2 taken as +Y0 so Jw's entry is +1 (sign_flipped).
problem: seed-q3-pr-cartesian
student: mistake-Mx-and-Jw-sign
answers:
  Mx:
    - [0, 0, 0, 0, 0, 0]
    - [0, 0, 0, 0, 0, 0]
    - [0, 0, "m1", 0, 0, 0]
    - [0, 0, 0, 0, 0, 0]
    - [0, 0, 0, 0, "Izz2", 0]
    - [0, 0, 0, 0, 0, 0]
  Jw: [[0, 0], [0, 1], [0, 0]]
