"""Built-in plugin: log readers (registered through the lfcs hooks)."""
