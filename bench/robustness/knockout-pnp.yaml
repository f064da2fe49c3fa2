# Pick-and-Place (can): the can is pulled 5 cm out of the hand once, as soon as it is held 4 cm
# above its rest height (the can rests at z = 0.86 in its bin).
perturbations:
  - kind: pull
    name: knocked out of the hand
    object: can
    direction: [1, 0, 0]
    when: "holding(can) and pos(can).z > 0.9"
    levels: [0.05]
