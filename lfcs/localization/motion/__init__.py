"""Odometry motion models and their fit to a log with known poses."""
