"""Recovery of a lost track: widening, then global re-localization."""
