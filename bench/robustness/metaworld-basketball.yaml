# Meta-World basketball-v3 (tasks/metaworld/basketball.goal): every kind at three levels, the nominal one
# among them; the schema is docs/robustness.md's.
perturbations:
  - {kind: mass, object: ball, levels: [1, 4, 10]}
  - {kind: friction, object: ball, levels: [0.5, 1, 2]}
  - {kind: size, object: ball, levels: [0.8, 1, 1.2]}
  - {kind: gain, levels: [0.5, 1, 2]}
  - {kind: placement, levels: [0.5, 1, 2]}
  - {kind: observation_noise, levels: [0, 0.005, 0.01]}
  - {kind: action_noise, levels: [0, 0.005, 0.01]}
  - {kind: delay, levels: [0, 2, 4]}
  - kind: pull
    object: ball
    direction: [1, 0, 0]
    when: "holding(ball) and pos(ball).z > 0.08"   # lifted: pulled out of the hand
    levels: [0, 0.04, 0.08]
  - {kind: move_target, object: target, direction: [0, 1, 0], at: 60, levels: [0, 0.03, 0.06]}
  - {kind: push_arm, direction: [0, 0, 1], at: 30, levels: [0, 0.5, 1]}
