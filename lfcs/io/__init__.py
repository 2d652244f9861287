"""File boundary: readers and writers (the only core modules touching files)."""
