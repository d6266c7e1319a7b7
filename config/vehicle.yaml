# Tracked vehicle and sediment parameters of the DSM simulator (ROS 2 parameter file).
# Every value here is the library default (dsm_sim.vehicle_params.VehicleParams and
# dsm_sim.sediment.SedimentParams; see src/dsm_sim/doc/vehicle.md). SI units throughout.
# "PARAMETERS.md" is shared/reference/PARAMETERS.md; "Table 1" is the paper's Table 1.

sim:
  ros__parameters:
    vehicle:
      mass: 32000.0               # kg in air (Table 1: 32 t)
      wet_weight: 107900.0        # N, weight in water (Table 1: 11 t; PARAMETERS.md 107.9 kN)
      length: 9.3                 # m (Table 1, 9.3 x 5.2 x 3.0)
      width: 5.2                  # m (Table 1)
      height: 3.0                 # m (Table 1)
      track_width: 1.2            # m, b of eq. 1 (PARAMETERS.md starting point)
      track_gauge: 4.0            # m, B, track centre distance (PARAMETERS.md)
      contact_length: 6.0         # m, track ground-contact length (PARAMETERS.md)
      sprocket_radius: 0.4        # m, r_s of eqs. 3, 5 (PARAMETERS.md)
      elements_per_track: 40      # contact elements per track (vehicle.md: numerics)
      cg_height: 1.5              # m above the contact plane: mid-height of the box (choice)
      yaw_inertia: 302750.0       # kg m^2, uniform 9.3 x 5.2 m box of 32 t (vehicle.md)
      added_mass_surge: 21000.0   # kg, displaced water 32 t - 11 t, C_a = 1 (vehicle.md)
      added_mass_sway: 21000.0    # kg, same choice
      added_inertia_yaw: 198680.0 # kg m^2, yaw_inertia x 21/32 (vehicle.md)
      drive_time_constant: 0.3    # s, sprocket first-order lag (choice, vehicle.md)
      max_track_speed: 1.0        # m/s, |r_s omega| limit (choice; 0.5 m/s operating speed)
      max_track_accel: 0.5        # m/s^2, rate limit of r_s omega (choice)
      tow_point: [-4.65, 0.0, 1.5]  # m, body frame: rear face, mid-height (riser hose joint)
      drag_source: cfd            # handbook | cfd: the fluid-resistance tables (vehicle.md)
      drag_table: ''              # handbook grid CSV; '' = packaged Hoerner table
      cfd_drag_table: ''          # cfd: translation table of `dsm cfd vehicle`; '' = shipped
      cfd_turning_table: ''       # cfd: turning table of `dsm cfd turning`; '' = shipped
      water_density: 1025.0       # kg/m^3 (PARAMETERS.md: use 1025; script had 1037)
      slip_speed_epsilon: 0.001   # m/s, standstill threshold of the slip ratio (vehicle.md)
      resistance_speed_epsilon: 0.01  # m/s, regularisation of the compaction resistance
    sediment:
      k_c: 2452.0                 # N/m^(n+1), cohesive modulus (PARAMETERS.md, SI)
      k_phi: 116690.0             # N/m^(n+2), frictional modulus (PARAMETERS.md, SI)
      n: 0.56                     # deformation exponent (PARAMETERS.md)
      c: 4000.0                   # Pa, cohesion (PARAMETERS.md: 4 kPa)
      phi: 5.0                    # deg, internal friction angle (PARAMETERS.md)
      K_omega: 0.035              # m, shear displacement at peak stress (PARAMETERS.md)
      K_r: 0.28                   # residual / peak shear stress (PARAMETERS.md)
      unloading_fraction: 0.01    # pressure falls to 0 over the last 1 % of z_max (PARAMETERS.md)
      full_contact_pressure: 500.0  # Pa, full cohesion of a light contact (regularisation)
      shear_damping_time: 0.03    # s, Kelvin-Voigt shear damping, zero in steady motion (vehicle.md)
