# Correct, as YAML lists: entries as strings and floats, G as a row [[0, 0]] (read as the column): all correct.
problem: seed-q2-pr
student: correct-lists
answers:
  M: [["m1 + m2", "0"], ["0", "Izz2"]]
  V: ["0", 0.0]
  G: [[0, 0]]
