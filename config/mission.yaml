# The coordinated mining mission of the paper's Section V (ROS 2 parameter file).
# `dsm run` adds the mode (lockstep / realtime) and what each node waits for at start.

sim:
  ros__parameters:
    duration: 1100.0          # s, simulated operation (paper, Section V; PARAMETERS.md)
    control_period: 0.1       # s, communication step between the simulator and the
                              #   controllers (the paper's co-simulation step is not given)
    coupling:
      vehicle_dt: 0.01        # s, vehicle physics step (sediment shear stiffness limit > 0.01)
      riser_dt: 0.1           # s, riser step of the implicit integrator: every analysis metric
                              #   within 1 % of 0.05 s, both 3 cm from 0.02 s (riser.md,
                              #   step size; bench/step_size_study.py)
      initial_pose: [0.0, 0.0, 0.0]   # m, m, rad: the start of the key-hole path
                                      #   (path_tracker start_x, start_y, start_heading)
      vessel_offset: [-40.0, -60.0]   # m in the vehicle's start frame: 40 m behind, 60 m to
                                      #   the right, away from the lanes (path_tracker
                                      #   first_turn: left). The span (69 m) is inside the
                                      #   planner's band, the first lane (104 m) drives away
                                      #   from the vessel only diagonally, and the vessel
                                      #   never needs to tow against the current (+x); from
                                      #   120 m straight behind, the slow vessel (0.2 m/s)
                                      #   let the span grow past 200 m on the first lane,
                                      #   the hose pulled the vehicle off its path (run
                                      #   recorded in src/dsm_control/doc/control.md)
      tow_force_time_constant: 1.0    # s, relaxation of the riser force handed to the
                                      #   vehicle (dsm_sim/system.py explains why)
    lockstep:
      timeout: 10.0           # s of wall time to wait for the commands of one step
      start_timeout: 120.0    # s of wall time to wait for the other nodes at start, and for
                              #   the answers to the first state
      settle_time: 0.5        # s after all nodes are seen, before the first state (`dsm run
                              #   --inprocess`: 0, nothing to discover)
    realtime:
      command_timeout: 1.0    # s without a track command before the tracks stop
    markers_period: 1.0       # s of sim time between /riser/markers messages
