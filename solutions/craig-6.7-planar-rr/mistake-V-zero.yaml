# "Point masses have no inertia, so there are no Coriolis or centrifugal terms": V = 0, incorrect with zero_given.
problem: craig-6.7-planar-rr
student: mistake-V-zero
answers:
  V: [0, 0]
