"""The components that ship with lfcs, registered as ordinary plugins.

Each module is one plugin, listed in the ``lfcs`` entry-point group of the
main distribution (``pyproject.toml``), exactly like a third-party plugin.
"""
