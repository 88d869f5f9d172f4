# The polar RP arm's Coriolis term 2 m2 d ḋ θ̇ copied into this PR arm, written in Unicode (ḋ1, θ̇2): V partial with nonzero_given.
problem: seed-q2-pr
student: mistake-V-rp-coriolis
answers:
  V: [0, "2*m2*d1*ḋ1*θ̇2"]
