"""Result files as Python rows: trials.csv text parsed into dicts, and atomic writes."""

import csv
import io
import os
import tempfile


def _value(text):
    if text == "":
        return None
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def csv_rows(text):
    """The rows of a CSV text (the results writers' trials.csv) as dicts, numbers as int or float, empty as None."""
    return [{k: _value(v) for k, v in row.items()} for row in csv.DictReader(io.StringIO(text))]


def dataframe(rows):
    """rows as a pandas DataFrame (needs python3-pandas)."""
    try:
        import pandas
    except ImportError as e:
        raise ImportError("a DataFrame needs pandas (Debian: python3-pandas)") from e
    return pandas.DataFrame(rows)


def write_atomically(path, text):
    """Writes text to path through a temporary file beside it, so that the file is complete or absent."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
