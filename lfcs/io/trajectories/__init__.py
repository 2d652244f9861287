"""Trajectory, ground-truth and relation files."""
