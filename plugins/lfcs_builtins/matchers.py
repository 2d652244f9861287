"""Built-in plugin: matchers (registered through the lfcs hooks)."""
