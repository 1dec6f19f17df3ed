"""Text tables of the command line (trim, maneuver summary, sweep, fly): numbers formatted one
way everywhere, columns as wide as their widest cell, words that agree with their counts.

Plain text only (no matplotlib, nothing of the library): the command line and the progress
lines (progress.py) import it for every number they print.
"""

import math


def number(value, spec="g"):
    """``value`` formatted with ``spec``, but an exact zero (or -0.0) as "0": "0.0000",
    "0.0e+00" and "-0" say less than "0" about a value that is exactly zero."""
    if isinstance(value, (int, float)) and not isinstance(value, bool) and value == 0:
        return "0"
    if isinstance(value, float) and not math.isfinite(value):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    return format(value, spec)


# an angle below this (deg) is floating-point round-off (a symmetric vehicle's lateral rudders
# at trim come out at 1e-16 deg), printed as 0; --json and the files keep the exact number
ANGLE_ROUND_OFF_DEG = 1e-9


def angle(value_deg, spec="g"):
    """An angle in degrees as ``number`` writes it, round-off (ANGLE_ROUND_OFF_DEG) as 0."""
    if isinstance(value_deg, float) and abs(value_deg) < ANGLE_ROUND_OFF_DEG:
        return "0"
    return number(value_deg, spec)


def plural(count, word, words=None):
    """'1 step', '2 steps', '0 steps' (``words``: an irregular plural)."""
    return f"{count} {word if count == 1 else (words or word + 's')}"


def table(header, rows, align, indent="", gap=2):
    """Lines of a table whose columns are as wide as their widest cell (header included),
    so that no number pushes the columns beside it out of line.

    ``header``: column titles, or None for a table without them; ``rows``: lists of cells
    (formatted strings); ``align``: one "<" (left) or ">" (right) per column; ``indent``:
    prefix of every line; ``gap``: spaces between columns."""
    cells = ([list(header)] if header else []) + [[str(c) for c in row] for row in rows]
    widths = [max(len(row[k]) for row in cells) for k in range(len(align))]
    return [indent + (" " * gap).join(f"{cell:{a}{w}}" for cell, a, w in zip(row, align, widths))
            .rstrip() for row in cells]
