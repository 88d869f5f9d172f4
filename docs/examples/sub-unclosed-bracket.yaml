problem: seed-q2-pr
answers: [1, 2
