"""DataFrames from the columns the native module builds (see ``src/columns.rs``)."""

from __future__ import annotations

import numpy as np
import pandas as pd


def column(kind: str, values: np.ndarray, extra):
    """One column: ``float`` as is, ``time`` as UTC datetime64, ``int`` as nullable Int64,
    ``category`` as a Categorical of the names in ``extra``."""
    if kind == "float":
        return values
    if kind == "time":
        return pd.DatetimeIndex(values.view("datetime64[ns]")).tz_localize("UTC")
    if kind == "int":
        return pd.arrays.IntegerArray(values, np.asarray(extra, dtype=bool))
    if kind == "category":
        return pd.Categorical.from_codes(values.astype(np.int8), categories=list(extra))
    raise ValueError(f"unknown column kind {kind!r}")


def frame(columns, attrs) -> pd.DataFrame:
    """A DataFrame from ``(name, kind, values, extra)`` tuples, with ``attrs`` attached."""
    data = {name: column(kind, values, extra) for name, kind, values, extra in columns}
    df = pd.DataFrame(data)
    df.attrs.update(attrs)
    return df
