"""Design sweeps from Python: the points of a sweep file, one point at a
time, and the table.

A sweep file (TOML, docs/sweep.md) names a base design, a command
(``validate``, ``psf``, ``through-focus``, ``edof``) and axes of dotted
design keys with their values. The points come in a fixed order (the
Cartesian product with the last axis fastest, zipped axes together, or a
Latin hypercube) and each has a seed derived from the sweep's seed and its
index, so a point's result does not depend on where it ran.

Map the points over any executor and build the same table as
``aperture sweep merge``::

    from dask.distributed import Client, LocalCluster
    import aperture.sweep as sw

    spec = "examples/sweep_psf.toml"
    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        futures = client.map(sw.run_point, [spec] * sw.count(spec), range(sw.count(spec)))
        rows = client.gather(futures)
    csv_text = sw.table(spec, rows)

Or run locally (threads) into a folder that the command line can resume
and merge: :func:`run`, :func:`merge`.
"""

from __future__ import annotations

import json
import math
from os import PathLike, fspath
from typing import Any, Iterable

from . import _native

__all__ = ["points", "count", "run_point", "table", "run", "merge"]

_RESERVED = ("index", "seed", "error", "seconds")


def _value(v: Any) -> Any:
    """A record value back as a Python number (non-finite floats are
    written as text in records)."""
    if v == "inf":
        return math.inf
    if v == "-inf":
        return -math.inf
    if v == "nan":
        return math.nan
    return v


def _record_value(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
    return v


def points(spec: str | PathLike, validate: bool = True) -> list[dict]:
    """The sweep's points, in order: one dict each, ``{"index": i,
    "seed": s, "<axis key>": value, ...}``. With ``validate`` (the default)
    every point's design is built and checked first; an invalid point
    raises ``ValueError`` naming the point and the key.
    """
    out = json.loads(_native.sweep_points_native(fspath(spec), validate))
    rows = []
    for p in out["points"]:
        row = {"index": p["index"]}
        row.update({k: _value(v) for k, v in p["values"]})
        row["seed"] = int(p["seed"])
        rows.append(row)
    return rows


def count(spec: str | PathLike) -> int:
    """The number of points (without validating them)."""
    return len(json.loads(_native.sweep_points_native(fspath(spec), False))["points"])


def run_point(spec: str | PathLike, index: int) -> dict:
    """Runs point ``index`` of the sweep file ``spec`` and returns its row:
    ``index``, the axis values under their dotted keys, ``seed``, the
    command's summary flattened into columns (``strehl``,
    ``energy_in_grid``, ...), ``error`` when the workflow failed at this
    point, and ``seconds``. Safe to call from any process or thread; it
    reads the sweep file each time (about a millisecond).
    """
    r = json.loads(_native.sweep_run_point_native(fspath(spec), int(index)))
    row: dict = {"index": r["index"]}
    row.update({k: _value(v) for k, v in r["values"]})
    row["seed"] = r["seed"]
    row.update({k: _value(v) for k, v in r["metrics"]})
    if r.get("error") is not None:
        row["error"] = r["error"]
    row["seconds"] = r["seconds"]
    return row


def _record(spec_hash: str, axes: list[str], row: dict) -> str:
    values = [[k, _record_value(row[k])] for k in axes if k in row]
    metrics = [[k, _record_value(v)] for k, v in row.items() if k not in axes and k not in _RESERVED]
    return json.dumps(
        {
            "sweep": spec_hash,
            "index": row["index"],
            "seed": row["seed"],
            "values": values,
            "metrics": metrics,
            "error": row.get("error"),
            "seconds": row.get("seconds", 0.0),
        }
    )


def table(spec: str | PathLike, rows: Iterable[dict]) -> str:
    """The CSV text of ``rows`` (from :func:`run_point`, in any order),
    exactly as ``aperture sweep merge`` writes it: one row per point,
    ordered by index."""
    info = json.loads(_native.sweep_points_native(fspath(spec), False))
    lines = [_record(info["hash"], info["axes"], r) for r in rows]
    return _native.sweep_table_native(fspath(spec), lines)


def run(
    spec: str | PathLike,
    out: str | PathLike,
    shard: str | None = None,
    workers: int | None = None,
    progress: bool = False,
) -> dict:
    """Runs the sweep (or shard ``"I/N"``) into the folder ``out`` on
    ``workers`` threads (default: all cores), skipping points already
    recorded there, as ``aperture sweep run`` does. Returns the run
    summary (``points``, ``in_shard``, ``already_done``, ``ran``,
    ``failed``, ``seconds``)."""
    return json.loads(_native.sweep_run_native(fspath(spec), fspath(out), shard, workers, progress))


def merge(out: str | PathLike) -> str:
    """The merged table of the sweep folder ``out`` as CSV text; raises
    ``ValueError`` listing the missing points if the sweep is incomplete."""
    return _native.sweep_merge_native(fspath(out))
