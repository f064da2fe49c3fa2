# The race evaluation (--evaluation adaptive-race: a set also stops once it has failed more
# training episodes than a set at the 95 % target may) for bebop's search, for bebop's search
# with the mixed design (a uniform point between each two screen points) and for the peers,
# beside bebop-scratch with the paper's adaptive rule, on the five Meta-World tasks of
# peers-gym.yaml (pip install -e ".[gym,peers]"). The runs share peers-gym's folder.
name: peers-gym-race
title: the race evaluation for bebop's search and the peers, Meta-World
tasks:
  - tasks/metaworld/basketball.goal
  - tasks/metaworld/door-open.goal
  - tasks/metaworld/peg-insert-side.goal
  - tasks/metaworld/dial-turn.goal
  - tasks/metaworld/lever-pull.goal
methods: [bebop-scratch, bebop-scratch-race, bebop-mixed-race, optuna-tpe-race, cmaes-race, smac-race]
repetitions: 3
budget_steps: 100000
stop_success: 0.95
protocol: confirmed
seeds: per-repetition
confirmation_episodes: 100
heldout_episodes: 100
jobs: 2
