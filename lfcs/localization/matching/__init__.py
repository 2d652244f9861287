"""Data association of observed lines with map lines."""
