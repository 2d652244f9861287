"""Reference values printed in the paper (Mastrogiovanni et al., §6.2, Tables 2 and 3).

The summarized correcting-power ratio ``R_{j/j1,j2}``: rows are the length
``epsilon_j`` of the single line (metres), columns the distance ranges
``rho_max-rho_min`` (metres) as printed, with an ASCII hyphen.  Values as
printed (Table 2, row 10 m, column 8-1 is printed ``0.3``).
"""

from __future__ import annotations

__all__ = ["PAPER_TABLES", "TABLE_ROWS", "column_range"]

#: Line lengths epsilon_j of the rows, metres.
TABLE_ROWS = (2.0, 4.0, 6.0, 8.0, 10.0)

#: ``{"table2": {"columns": [...], "values": [[...], ...]}, "table3": {...}}``.
PAPER_TABLES = {
    "table2": {
        "columns": ("2-1", "4-1", "6-1", "8-1", "10-1", "12-1",
                    "4-2", "6-2", "8-2", "10-2", "12-2"),
        "values": (
            (0.31, 0.24, 0.24, 0.25, 0.25, 0.25, 0.26, 0.25, 0.25, 0.25, 0.25),
            (0.43, 0.26, 0.23, 0.24, 0.25, 0.25, 0.28, 0.24, 0.25, 0.25, 0.25),
            (0.64, 0.33, 0.25, 0.24, 0.25, 0.25, 0.35, 0.26, 0.25, 0.25, 0.26),
            (0.91, 0.44, 0.30, 0.26, 0.25, 0.25, 0.48, 0.32, 0.27, 0.26, 0.26),
            (1.25, 0.60, 0.38, 0.30, 0.27, 0.26, 0.65, 0.40, 0.31, 0.28, 0.27),
        ),
    },
    "table3": {
        "columns": ("6-4", "8-4", "10-4", "12-4", "8-6", "10-6", "12-6",
                    "10-8", "12-8", "12-10"),
        "values": (
            (0.29, 0.28, 0.27, 0.26, 0.31, 0.29, 0.28, 0.32, 0.30, 0.32),
            (0.27, 0.27, 0.27, 0.27, 0.29, 0.29, 0.28, 0.31, 0.30, 0.33),
            (0.29, 0.27, 0.27, 0.27, 0.29, 0.29, 0.28, 0.31, 0.30, 0.32),
            (0.35, 0.29, 0.27, 0.27, 0.31, 0.29, 0.29, 0.31, 0.30, 0.32),
            (0.44, 0.33, 0.29, 0.28, 0.35, 0.31, 0.29, 0.33, 0.31, 0.33),
        ),
    },
}


def column_range(label: str) -> tuple[float, float]:
    """``"12-4"`` -> ``(rho_max, rho_min) = (12.0, 4.0)`` metres."""
    rho_max, rho_min = label.split("-")
    return float(rho_max), float(rho_min)
