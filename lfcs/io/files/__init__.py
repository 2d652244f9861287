"""Write infrastructure and generic file primitives: atomic outputs, output guards, text and JSON/TOML files."""
