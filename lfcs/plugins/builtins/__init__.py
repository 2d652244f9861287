"""The components that ship with lfcs, registered as pytest registers its own.

Each module is one built-in plugin: it holds only ``lfcs_register_*`` hook
implementations that register components whose classes and parameter models
live in the core (:mod:`lfcs.mapping`, :mod:`lfcs.scans`,
:mod:`lfcs.localization`) or at the file boundary (:mod:`lfcs.io`).
:func:`lfcs.plugins.manager.get_plugin_manager` registers them on the plugin manager
directly, under the names below, through the same hooks third-party plugins
implement; entry points are only for third parties.  The CLI's own commands
are not a plugin (:mod:`lfcs.cli.main` adds them), so no ``--block`` can
remove them.

May import: anything but :mod:`lfcs.cli`.
"""

__all__ = ["BUILTIN_PLUGINS"]

#: Plugin name -> module, in registration order.
BUILTIN_PLUGINS = {
    "lfcs-plan-readers": "lfcs.plugins.builtins.plan_readers",
    "lfcs-log-readers": "lfcs.plugins.builtins.log_readers",
    "lfcs-bag-readers": "lfcs.plugins.builtins.bag_readers",
    "lfcs-scan-filters": "lfcs.plugins.builtins.scan_filters",
    "lfcs-extractors": "lfcs.plugins.builtins.extractors",
    "lfcs-matchers": "lfcs.plugins.builtins.matchers",
    "lfcs-gates": "lfcs.plugins.builtins.gates",
    "lfcs-motion-models": "lfcs.plugins.builtins.motion_models",
}
