"""Built-in plugin: motion models (registered through the lfcs hooks)."""
