"""Built-in plugin: gates (registered through the lfcs hooks)."""
