"""GPS/odometry localiser with mode switching and Exit re-anchoring."""
