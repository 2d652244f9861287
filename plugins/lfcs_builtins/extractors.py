"""Built-in plugin: extractors (registered through the lfcs hooks)."""
