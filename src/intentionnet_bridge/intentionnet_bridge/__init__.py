"""Robot side: MuJoCo simulation of the Spot and the real Spot backend."""
