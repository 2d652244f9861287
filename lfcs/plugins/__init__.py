"""The plugin layer: extension points, registries of components, the plugin manager.

* :mod:`.hookspecs` -- every hook (extension point) of lfcs in one module, and
  ``hookimpl``, the marker a plugin's hooks wear;
* :mod:`.registry` -- registries of named, configurable components;
* :mod:`.manager` -- the plugin manager (built-ins and the ``lfcs`` entry-point
  group) and the registries it fills;
* :mod:`.builtins` -- the built-in plugins, hook implementations only (the
  manager registers them directly, as pytest registers its own).

The contracts components honour are :mod:`lfcs.components` (the numeric core
uses them, so they stand below this package).  This package imports nothing, so
a plugin importing :mod:`.hookspecs` loads neither the manager nor the built-ins.
"""
