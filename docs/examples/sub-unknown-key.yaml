problem: seed-q2-pr
answer:
  M: 0
