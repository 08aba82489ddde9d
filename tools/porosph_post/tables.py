"""The CSV writer shared by the post-processing tools (standard library only).

Every table the tools write has one header row and one row per record; a real number is written
with `digits` significant digits (NaN as `nan`, which numpy and csv readers parse back), an integer
as itself, anything else as its text.
"""

import csv
import numbers


def _cell(value, digits):
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return f"{float(value):.{digits}g}"
    return str(value)


def write_csv(path, header, rows, digits=10):
    """Write header and rows (iterables of cells) to path as CSV with '\\n' line ends."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        for r in rows:
            w.writerow([_cell(v, digits) for v in r])
