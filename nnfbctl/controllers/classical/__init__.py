"""Classical laws: PD, computed torque, feedback linearization."""
