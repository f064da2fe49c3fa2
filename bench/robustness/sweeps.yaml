# Robustness sweeps of the benchmark suites' tuned trees (bench/robustness.py; docs/robustness.md).
episodes: 100
sweeps:
  - {name: lift-knockout, title: "Lift: knocked out of the hand once", run: seven/lift/bebop-scratch/rep0,
     perturb: bench/robustness/knockout-lift.yaml, open_loop: true}
  - {name: pnp-knockout, title: "Pick-and-Place (can): knocked out of the hand once", run: seven/pnp/bebop-scratch/rep0,
     perturb: bench/robustness/knockout-pnp.yaml, open_loop: true}
  - {name: lift-noise-randomized, title: "Lift: sensing noise, tuned nominally and under 2 cm noise",
     run: seven/lift/bebop-scratch/rep0, perturb: bench/robustness/lift-noise.yaml,
     randomize: bench/robustness/lift-noise-hardest.yaml}
  - {name: metaworld-assembly, title: "Meta-World assembly: every perturbation", run: metaworld/metaworld-assembly/bebop-scratch/rep0,
     perturb: bench/robustness/metaworld-assembly.yaml}
  - {name: metaworld-basketball, title: "Meta-World basketball: every perturbation", run: metaworld/metaworld-basketball/bebop-scratch/rep0,
     perturb: bench/robustness/metaworld-basketball.yaml}
  - {name: metaworld-bin-picking, title: "Meta-World bin-picking: every perturbation", run: metaworld/metaworld-bin-picking/bebop-scratch/rep0,
     perturb: bench/robustness/metaworld-bin-picking.yaml}
