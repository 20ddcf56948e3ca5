"""Imitation learning in simulation: procedural worlds, the expert teleoperator, recording, DAgger, evaluation."""
