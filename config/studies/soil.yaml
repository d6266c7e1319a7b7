# Sediment shear parameters K_omega and K_r of eq. (2) (`dsm sweep config/studies/soil.yaml`):
# a Latin hypercube of 16 points around the reference soil of config/vehicle.yaml (35 mm,
# 0.28; PARAMETERS.md) and a ranking of the two by standardised regression coefficients.
name: soil
factors:
  sim.sediment.K_omega: {range: [0.02, 0.06]}   # m, shear displacement at peak stress
  sim.sediment.K_r: {range: [0.15, 0.45]}       # residual / peak shear stress
design: {type: lhs, samples: 16, seed: 1}
duration: 1100.0
metrics: [slip.abs_p95, slip.left_mean, tracking.e_abs_max_m]
