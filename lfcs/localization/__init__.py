"""Localization: motion models, map building from logs, trajectory evaluation."""
