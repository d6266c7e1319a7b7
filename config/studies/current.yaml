# Surface current (`dsm sweep config/studies/current.yaml`): the current at the surface is
# current_base + current_amplitude (config/riser.yaml: 0.15 + 0.622 m/s, PARAMETERS.md), here
# from 0.35 to 1.35 m/s towards +x; each metric against the factor.
name: current
factors:
  sim.riser.ocean.current_amplitude: {range: [0.2, 1.2], levels: 5}
design: grid
duration: 1100.0
metrics: [tracking.e_abs_max_m, buffer.offset_max_m, riser.rigid_angle_max_deg,
          riser.vehicle_force_x_final_N]
