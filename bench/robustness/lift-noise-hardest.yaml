# Lift tuned under the hardest level of lift-noise.yaml: every episode's positions read with σ = 2 cm.
perturbations:
  - {kind: observation_noise, levels: [0.02]}
