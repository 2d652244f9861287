"""Built-in plugin: plan readers (registered through the lfcs hooks)."""
