"""Reading longjump's CSV tables (src/io/table.hpp) from the plotting scripts.

A table is: '#' comment lines, one header line of column names, rows of numbers.
Debian's python3 with numpy only.
"""
import numpy as np


def read_table(path):
    """Returns (comments, data): the '#' lines without the '#' (stripped) and a numpy
    structured array whose fields are the column names."""
    comments, lines = [], []
    with open(path) as f:
        for line in f:
            if not line.strip():
                continue
            if not lines and line.startswith("#"):
                comments.append(line[1:].strip())
            else:
                lines.append(line)
    if len(lines) < 2:
        raise SystemExit(f"{path}: no data rows")
    data = np.genfromtxt(lines, delimiter=",", names=True, deletechars="")
    return comments, np.atleast_1d(data)


def read_csv(path):
    """The data only (see read_table)."""
    return read_table(path)[1]
