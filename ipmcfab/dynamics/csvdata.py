"""Reading measured columns from a CSV file, with one-line errors that say what to fix."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ipmcfab.errors import DataError

__all__ = ["read_columns"]


def read_columns(
    path: str | Path,
    columns: list[str],
    optional: tuple[str, ...] = (),
    min_rows: int = 3,
) -> dict[str, NDArray[np.float64]]:
    """Read named numeric columns from a CSV file with a header row.

    Args:
        path: the CSV file.
        columns: names of the columns that must be present.
        optional: names read only if present.
        min_rows: fewest data rows accepted.

    Returns:
        Each present column as a float array (n_rows,).

    Raises:
        DataError: missing file, no header, missing column (listing those present), a value
            that is not a finite number (naming its line and column), too few rows.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise DataError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"{path}: cannot read it as text ({exc.__class__.__name__})") from None
    rows = [row for row in csv.reader(text.splitlines()) if any(cell.strip() for cell in row)]
    if not rows:
        raise DataError(f"{path}: empty file; expected a header row naming {', '.join(columns)}")
    header = [cell.strip() for cell in rows[0]]
    missing = [name for name in columns if name not in header]
    if missing:
        raise DataError(
            f"{path}: no column {', '.join(missing)} in the header ({', '.join(header)}); "
            "name the columns with the command's column options"
        )
    wanted = list(columns) + [name for name in optional if name in header]
    index = {name: header.index(name) for name in wanted}
    values: dict[str, list[float]] = {name: [] for name in wanted}
    for line, row in enumerate(rows[1:], start=2):
        for name, col in index.items():
            cell = row[col].strip() if col < len(row) else ""
            try:
                number = float(cell)
            except ValueError:
                raise DataError(
                    f"{path}: line {line}, column {name}: {cell!r} is not a number"
                ) from None
            if not math.isfinite(number):
                raise DataError(f"{path}: line {line}, column {name}: {cell!r} is not finite")
            values[name].append(number)
    n_rows = len(rows) - 1
    if n_rows < min_rows:
        raise DataError(f"{path}: {n_rows} data rows; at least {min_rows} are needed for a fit")
    return {name: np.array(v, dtype=float) for name, v in values.items()}
