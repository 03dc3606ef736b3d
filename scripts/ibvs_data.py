"""Reading the testbed's output files: shared by plot_run.py, plot_batch.py and mc_report.py.

Imported as `import ibvs_data` by the scripts next to it (Python puts the folder of the script
it runs first on sys.path). Standard library only; Debian's /usr/bin/python3.
"""

import csv
import math
import os


class InputError(Exception):
    """An output folder or file that cannot be read; the message names the file and what was
    expected. The scripts print it and exit with code 2."""


def to_float(text):
    """A CSV field as a float: NaN for an empty field, `nan` and any other non-number."""
    if text is None or text.strip() == "":
        return math.nan
    try:
        return float(text)
    except ValueError:
        return math.nan


def read_csv(path, required=(), hint="", same_width=False):
    """(header, rows) of a CSV file with a header row, rows as lists of strings (blank lines
    skipped). InputError when the file is missing (`hint` is appended to that message), has no
    header, lacks one of the `required` columns, has no data rows or — with `same_width` — a
    row whose field count differs from the header's."""
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such file" + (f" ({hint})" if hint else ""))
    rows = []
    try:
        with open(path, newline="") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if not header:
                raise InputError(f"{path}: empty file, expected a header row")
            for r in reader:
                if same_width and r and len(r) != len(header):
                    raise InputError(f"{path}:{reader.line_num}: {len(r)} fields, the header "
                                     f"has {len(header)}")
                if r:
                    rows.append(r)
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise InputError(f"{path}: cannot read it as CSV: {e}") from None
    missing = [c for c in required if c not in header]
    if missing:
        raise InputError(f"{path}: header lacks required column(s): {', '.join(missing)}")
    if not rows:
        raise InputError(f"{path}: no data rows")
    return header, rows
