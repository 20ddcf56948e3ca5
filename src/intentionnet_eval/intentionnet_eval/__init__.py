"""Metrics, classical baselines (PID, DWA) and the paper experiments."""
