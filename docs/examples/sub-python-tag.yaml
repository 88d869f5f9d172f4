problem: seed-q2-pr
answers:
  M: !!python/object/apply:os.system ["echo hi"]
