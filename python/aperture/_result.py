"""Result objects of the studies: the summary JSON as attributes, plus arrays."""

from __future__ import annotations

import copy
import csv
import io
from typing import Any

import numpy as np


class Result:
    """A study's result.

    Its fields mirror the summary JSON that the command line writes (the
    same serde types produce both): ``r.strehl``, ``r.designs[0]["name"]``,
    nested objects as dicts. Arrays (frames, images, tables) are attributes
    too. ``to_dict()`` returns the summary as plain Python data.
    """

    def __init__(self, summary: dict, **arrays: Any) -> None:
        object.__setattr__(self, "_summary", summary)
        object.__setattr__(self, "_arrays", arrays)

    def __getattr__(self, name: str) -> Any:
        arrays = object.__getattribute__(self, "_arrays")
        if name in arrays:
            return arrays[name]
        summary = object.__getattribute__(self, "_summary")
        if name in summary:
            return summary[name]
        if name.endswith("_") and name[:-1] in summary:  # lambda_ for "lambda"
            return summary[name[:-1]]
        raise AttributeError(
            f"{type(self).__name__} has no field {name!r}; fields: {', '.join(self.fields())}"
        )

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is read-only")

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self.fields()))

    def fields(self) -> list[str]:
        """The names of the summary's fields and of the arrays."""
        return list(self._summary) + list(self._arrays)

    def to_dict(self) -> dict:
        """The summary (a deep copy), as the command line's summary.json."""
        return copy.deepcopy(self._summary)

    def __repr__(self) -> str:
        shown = ", ".join(self.fields()[:8])
        more = ", …" if len(self.fields()) > 8 else ""
        return f"{type(self).__name__}({shown}{more})"


def table(text: str) -> dict[str, np.ndarray]:
    """A CSV table (header line, numbers) as a dict of float64 columns."""
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return {}
    header, body = rows[0], [r for r in rows[1:] if r]
    cols = np.array([[float(v) if v not in ("", "NaN", "nan") else np.nan for v in r] for r in body])
    if cols.size == 0:
        return {h: np.zeros(0) for h in header}
    return {h: cols[:, k].copy() for k, h in enumerate(header)}
