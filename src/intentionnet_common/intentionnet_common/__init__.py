"""Shared helpers: ROS parameter/status/geometry conversions and test isolation."""
