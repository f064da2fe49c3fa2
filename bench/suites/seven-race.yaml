# The race evaluation (--evaluation adaptive-race) on the robosuite scenes of the seven suite
# whose design point 0 is not solved, beside bebop-scratch with the paper's adaptive rule, on the
# same seeds. The runs share the seven suite's folder.
name: seven-race
title: the race evaluation on robosuite Door and Nut
tasks: [door, nut]
methods: [bebop-scratch, bebop-scratch-race]
repetitions: 3
budget_steps: 100000
stop_success: 0.95
protocol: confirmed
seeds: per-repetition
confirmation_episodes: 100
heldout_episodes: 100
jobs: 2
