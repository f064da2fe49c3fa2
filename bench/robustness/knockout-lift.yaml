# Lift: the cube is pulled 5 cm out of the hand once, as soon as it is held 2 cm above its rest
# height (the cube rests at z = 0.82 on robosuite's table).
perturbations:
  - kind: pull
    name: knocked out of the hand
    object: cube
    direction: [1, 0, 0]
    when: "holding(cube) and pos(cube).z > 0.84"
    levels: [0.05]
