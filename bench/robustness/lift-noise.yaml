# Lift: Gaussian noise on every observed position (σ in metres), the nominal level among them.
perturbations:
  - {kind: observation_noise, levels: [0, 0.01, 0.02]}
