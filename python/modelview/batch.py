"""`modelview batch` results as arrays (docs/batch.md): RESULTS/results.csv, one row
per fit (match) or per true vehicle (recognize), read into one numpy array per column."""

import csv
import os

import numpy as np

from ._modelview import InputError


def _input_error(path, problem):
    error = InputError(f"{path}: {problem}")
    error.file, error.key, error.problem = path, "", problem
    return error


def _column(values):
    """A float64 array when every non-empty value is a number (empty -> NaN), else str."""
    try:
        return np.array([float(v) if v != "" else np.nan for v in values], dtype=np.float64)
    except ValueError:
        return np.array(values, dtype=str)


def batch_results(results_dir):
    """{column name: array} from results_dir/results.csv, in the data set's order.

    Numeric columns are float64 (empty cells NaN), the others str; "true"/"false"
    columns are bool. Raises InputError (a ValueError) naming the file when it is
    missing or malformed.
    """
    path = os.path.join(results_dir, "results.csv")
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        raise _input_error(path, f"cannot read the batch results ({e.strerror})") from None
    except (UnicodeDecodeError, csv.Error) as e:
        raise _input_error(path, f"not a CSV file ({e})") from None
    if not rows:
        raise _input_error(path, "empty (no header line)")
    header, body = rows[0], rows[1:]
    for i, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise _input_error(path, f"line {i}: {len(row)} fields, the header has {len(header)}")
    columns = {}
    for j, name in enumerate(header):
        values = [row[j] for row in body]
        if values and all(v in ("true", "false") for v in values):
            columns[name] = np.array([v == "true" for v in values], dtype=bool)
        else:
            columns[name] = _column(values)
    return columns
