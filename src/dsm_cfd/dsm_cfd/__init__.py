"""CFD pipeline of the deep-sea mining simulator: OpenFOAM v1912 cases of the tracked vehicle
(resistance in translation, yaw moment in turning) and of the riser's buoyancy modules,
reduced to the coefficient tables the simulator reads."""
