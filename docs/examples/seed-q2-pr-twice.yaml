problem: seed-q2-pr
answers: {G: [0, 0]}
---
problem: seed-q2-pr
answers: {G: [0, 0]}
