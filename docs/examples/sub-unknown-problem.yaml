problem: seed-q1-one-link
answers:
  M: 0
