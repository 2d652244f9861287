"""Result files: evaluation, sign-off, audit, extracted lines and their shared report fields."""
