# Lifting system (riser) and surface vessel of the simulator node `sim`.
# Loaded by dsm_sim.riser.RiserParams.from_dict(riser) and VesselParams.from_dict(vessel);
# every key is optional (defaults are these values), unknown keys are rejected by name.
# Sources: paper = shared/reference/paper.md (Table 1, eqs. 6-10); PARAMETERS.md =
# shared/reference/PARAMETERS.md; riser.md = src/dsm_sim/doc/riser.md (choices made here).
sim:
  ros__parameters:
    riser:
      rigid:
        length: 900.0                 # m, paper Table 1
        element_length: 10.0          # m, PARAMETERS.md (companion script: 10 m bodies)
        outer_diameter: 0.219         # m, paper Table 1
        inner_diameter: 0.1936        # m, PARAMETERS.md: wall 12.7 mm
        youngs_modulus: 207.0e+9       # Pa, PARAMETERS.md
        poisson_ratio: 0.29           # PARAMETERS.md
        mass_in_air: 75.0e+3           # kg, paper Table 1
        mass_in_water: 46.3e+3         # kg, paper Table 1 (504.7 N/m wet)
        axial_damping_time: 0.235     # s, PARAMETERS.md companion 4e+7 N s/m / EA/l (riser.md)
        shear_damping_time: 0.235     # s, riser.md (companion 2.5e+6 gives 23 s: a dashpot)
        torsion_damping_time: 0.142   # s, PARAMETERS.md companion 1e+5 / GJ/l
        bending_damping_time: 0.220   # s, PARAMETERS.md companion 2e+5 / EI/l
        # axial_stiffness: N/m, unset = eq. (8) EA/l (PARAMETERS.md)
        yield_strength: 555.0e+6      # Pa, SMYS of API 5L PSL 2 grade X80 (L555) (riser.md)
        design_factor: 0.6666666666666666  # von Mises allowable / SMYS: API RP 2RD C_a = 2/3, C_f = 1 (operating)
      pump:
        length: 6.4                   # m, paper Table 1
        diameter: 0.75                # m, paper Table 1
        mass_in_air: 7.5e+3            # kg, paper Table 1
        mass_in_water: 6.5e+3          # kg, paper Table 1
        drag_coefficient: 1.2         # riser.md (as the pipes, PARAMETERS.md)
        added_mass_coefficient: 1.0   # riser.md (circular cylinder)
      buffer:
        width: 4.0                    # m, paper Table 1
        breadth: 4.0                  # m, paper Table 1
        height: 6.0                   # m, paper Table 1 (along the riser axis)
        mass_in_air: 25.0e+3           # kg, paper Table 1
        mass_in_water: 22.7e+3         # kg, paper Table 1
        drag_coefficient: 1.2         # riser.md (blunt box)
        added_mass_coefficient: 1.0   # riser.md (of the displaced volume, all axes)
      flexible:
        length: 300.0                 # m, paper Table 1
        element_length: 2.0           # m, PARAMETERS.md (companion: 2 m bodies)
        outer_diameter: 0.205         # m, paper Table 1 / PARAMETERS.md
        inner_diameter: 0.150         # m, PARAMETERS.md
        youngs_modulus: 2.32e+9        # Pa, PARAMETERS.md
        poisson_ratio: 0.4            # PARAMETERS.md
        mass_in_air: 12.0e+3           # kg, paper Table 1
        mass_in_water: 7.2e+3          # kg, paper Table 1 (235.4 N/m wet)
        axial_damping_time: 2.25e-4   # s, PARAMETERS.md companion 4e+3 / EA/l
        shear_damping_time: 0.116     # s, PARAMETERS.md companion 2.5e+4 / 12EI/l^3
        torsion_damping_time: 0.0234  # s, PARAMETERS.md companion 1.2e+3 / GJ/l
        bending_damping_time: 0.307   # s, PARAMETERS.md companion 2.2e+4 / EI/l
        # axial_stiffness: 1.8e+8      # N/m, the companion value (PARAMETERS.md); unset = eq. (8)
        minimum_bend_radius: 1.33     # m, outer radius / the 7.7 % strain API Spec 17J allows PE and PA (riser.md)
      modules:
        # One list per module field, module 1 first (ROS 2 parameters hold no list of
        # tables). The paper's "total buoyant force of 126 kN" (split 1/3 : 2/3,
        # PARAMETERS.md) is read as the modules' buoyant force rho g V (4.18 and 8.35 m^3):
        # syntactic foam of 550 kg/m^3 weighs 2.30 t and 4.59 t, so the net lift is 19.5 and
        # 38.9 kN, less than the hose's 70.6 kN wet weight, and the hose hangs in the saddle
        # (lazy-wave) shape (riser.md). Read as net lift, 126 kN floats the hose and pulls the
        # vehicle's rear up by ~70 kN, which lifts it off the soil.
        buoyancy: [19462.0, 38926.0]       # N net upward force in water
        arc_position: [210.0, 230.0]       # m from the buffer along the hose: the vehicle
                                           #   carries the paper's ~20 kN; its sag bend
                                           #   rests ~40 m on the seabed, which the paper's
                                           #   load with a small pull forces for any layout
                                           #   (riser.md, module positions)
        mass_in_air: [2297.0, 4595.0]      # kg, syntactic foam, 550 kg/m^3
        diameter: [1.33, 1.63]             # m: cylinders of the foam's 4.18 and 8.35 m^3, the
                                           #   drag size (riser.md)
        length: [3.0, 4.0]                 # m, riser.md
        drag_coefficient: [1.2, 1.2]       # broadside, on D L (riser.md)
        axial_drag_coefficient: [1.2, 1.2] # end-on, on pi D^2 / 4 (riser.md)
        added_mass_coefficient: [1.0, 1.0] # riser.md
      module_drag:
        source: cfd                   # handbook: the modules' coefficients above; cfd: the
                                      #   rows of `dsm cfd module`'s table (riser.md)
        table: ''                     # cfd: the module drag table; '' = shipped
      ocean:
        water_density: 1025.0         # kg/m^3, PARAMETERS.md (companion 1037 reachable here)
        gravity: 9.81                 # m/s^2 (PARAMETERS.md's wet weights use it)
        water_depth: 1000.0           # m, PARAMETERS.md (sea trial)
        current_base: 0.15            # m/s, PARAMETERS.md current profile
        current_amplitude: 0.622      # m/s, PARAMETERS.md
        current_exponent: 12.0        # PARAMETERS.md
        current_direction_deg: 0.0    # towards +x, riser.md
        waves:                        # one sea for the riser (eq. 9) and the vessel (riser.md,
                                      #   sea state)
          type: none                  # none | airy | jonswap | pierson_moskowitz: none is the
                                      #   paper's calm sea
          height: 0.0                 # m, airy: wave height H
          period: 10.0                # s, airy: period T
          hs: 0.0                     # m, jonswap / pierson_moskowitz: significant wave height
          tp: 10.0                    # s, peak period
          gamma: 3.3                  # jonswap peak enhancement, 1..7: the JONSWAP mean value
                                      #   (Hasselmann et al. 1973, DNV-RP-C205 3.5.5)
          direction_deg: 0.0          # mean direction of propagation, from +x counter-clockwise
          spreading_s: 0.0            # cos-2s spreading exponent (DNV-RP-C205 3.5.8); 0:
                                      #   long-crested
          components: 200             # frequency components over [0.5, 5] x the peak frequency
                                      #   (0.016 rad/s bins at Tp 9 s, riser.md sea state)
          seed: 1                     # random frequencies, phases and directions
          ramp_time: 60.0             # s, the field ramps in as 0.5 (1 - cos(pi t / T)):
                                      #   six 10-s periods, no start-up shock
        drag_normal: 1.2              # PARAMETERS.md, on the outer diameter
        drag_tangential: 0.008        # riser.md, skin friction on pi d
        added_mass_coefficient: 1.0   # paper eq. (9) C_m, riser.md
        seabed_stiffness: 1.0e+4      # N/m per m resting, per m pressed in: the hose (235 N/m
                                      #   wet) rests 2.4 cm deep in the sediment (riser.md)
        seabed_damping: 1.0e+3        # N s/m per m, about 0.6 of critical for the hose
      slurry:
        friction_factor: 0.02         # PARAMETERS.md (eq. 10, typical lifting practice)
        density: 1150.0               # kg/m^3, PARAMETERS.md
        velocity: 4.0                 # m/s, PARAMETERS.md
        friction_reaction: pump       # pump | none: the pump takes the reaction of the wall
                                      #   friction (none: the paper's way), riser.md
      tow_joint:
        stiffness: 1.0e+6             # N/m, the hose end's ball joint at the vehicle's tow
                                      #   point: 1 cm under 10 kN (riser.md, tow joint)
        damping: 8.0e+3               # N s/m (2x the companion's hose axial damping)
      integrator:
        theta: 0.6                    # riser.md (0.5 trapezoidal .. 1 backward Euler)
        jacobian_interval: 100        # steps between iteration-matrix refreshes, riser.md
        jacobian_rotation: 0.01       # rad a body may turn before its connectors' blocks
                                      #   are recomputed; in waves at most 0.001 (riser.md)
        static_tolerance: 0.1         # N / N m, largest static residual, riser.md
        static_max_iterations: 400    # Newton iterations of the static solution
    vessel:
      natural_frequency: 0.05         # rad/s, riser.md (DP response)
      max_speed: 1.0                  # m/s, riser.md
      max_acceleration: 0.05          # m/s^2, riser.md
      max_yaw_rate: 0.01              # rad/s, riser.md
      hangoff_point: [10.0, 0.0, 0.0] # m, vessel frame (x bow, y port, z up) from the RAO's
                                      #   reference point: the moonpool on the centreline,
                                      #   10 m forward of it (assumed, riser.md "Vessel in
                                      #   waves"), the riser top at the sea surface (paper
                                      #   Fig. 1); it is the DP point
      rao_file: ''                    # '' = the shipped RAO (dsm_sim/data, riser.md)
      wave_motion: true               # first-order motion in waves (false: DP motion only)
