# bebop's search against other libraries' optimizers on the Meta-World and Fetch tasks whose
# design point 0 (the domain's generic defaults) does not solve them in the from-scratch suites:
# the same tuner, evaluation, seeds and budget (pip install -e ".[gym,peers]").
name: peers-gym
title: bebop-scratch and the peers where Meta-World and Fetch need search
tasks:
  - tasks/metaworld/basketball.goal
  - tasks/metaworld/door-open.goal
  - tasks/metaworld/peg-insert-side.goal
  - tasks/metaworld/dial-turn.goal
  - tasks/metaworld/lever-pull.goal
  - tasks/metaworld/bin-picking.goal
  - tasks/fetch/push.goal
  - tasks/fetch/slide.goal
methods: [bebop-scratch, bebop-scratch-paired, optuna-tpe, cmaes, random, smac]
repetitions: 3
budget_steps: 100000
stop_success: 0.95
protocol: confirmed
seeds: per-repetition
confirmation_episodes: 100
heldout_episodes: 100
jobs: 2
