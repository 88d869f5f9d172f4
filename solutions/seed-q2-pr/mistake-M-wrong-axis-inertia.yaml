# Joint 2 turns about -Y0, so Iyy2 used instead of Izz2 (the moment about its own Z2 axis): M partial, no specific code.
problem: seed-q2-pr
student: mistake-M-wrong-axis-inertia
answers:
  M: [["m1 + m2", 0], [0, "Iyy2"]]
