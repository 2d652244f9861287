"""Localization: the EKF pipeline, its matchers, recovery and global re-localization."""
