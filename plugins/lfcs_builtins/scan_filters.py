"""Built-in plugin: scan filters (registered through the lfcs hooks)."""
