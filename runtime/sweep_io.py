"""Sweep results on disk: CSV for small runs, Parquet (pyarrow) for large ones.

Columns, in order: the parameters of the points (their names), ``lambda_1..k`` (sorted roots),
``branch_1..k`` and ``mac_1..k`` (tracked branches and their MAC, when tracked), with a
controller ``zeta_cl_1..k`` and ``stable`` (closed-loop damping of a Monte Carlo), ``status``
(converged / fewer_roots / failed). CSV prints parameters to 10, roots to 12 significant digits
and MAC to 6 decimals; Parquet keeps every float64 bit. Both are written atomically.
"""
from __future__ import annotations

import csv
import io

import numpy as np

from .files import write_bytes_atomic, write_text_atomic


def columns(res) -> dict:
    """{column name: 1-D array} of a SweepResult, in file order."""
    k = res.sorted.shape[1]
    cols = {name: res.points[:, j] for j, name in enumerate(res.names)}
    cols.update({f"lambda_{i + 1}": res.sorted[:, i] for i in range(k)})
    if res.tracked is not None:
        cols.update({f"branch_{i + 1}": res.tracked[:, i] for i in range(k)})
        cols.update({f"mac_{i + 1}": res.mac[:, i] for i in range(k)})
    cols.update(res.extra or {})
    cols["status"] = np.asarray(res.status, dtype=str)
    return cols


def _fmt(name):
    if name == "stable":
        return "{:d}"
    if name.startswith(("lambda_", "branch_", "zeta_cl_", "min_return", "gain_margin",
                        "phase_margin")):
        return "{:.12g}"
    return "{:.6f}" if name.startswith("mac_") else "{:.10g}"


def csv_text(res) -> str:
    """A sweep result as CSV text (parameter columns, sorted roots, branches, MAC, status)."""
    cols = columns(res)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\r\n")
    w.writerow(list(cols))
    fmts = [None if n == "status" else _fmt(n).format for n in cols]
    for row in zip(*cols.values()):
        w.writerow([v if f is None else f(v) for f, v in zip(fmts, row)])
    return buf.getvalue()


def write_csv(res, path):
    """``path`` ← the CSV table of ``res`` (atomic)."""
    return write_text_atomic(path, csv_text(res))


def write_parquet(res, path, metadata: dict | None = None):
    """``path`` ← the Parquet table of ``res`` (float64 columns, status as a dictionary
    column; ``metadata`` {key: text} goes into the file's key-value metadata); atomic."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    cols = columns(res)
    def array(n, v):
        if n == "status":
            return pa.array(v).dictionary_encode()
        return pa.array(v, pa.bool_() if v.dtype == bool else pa.float64())
    arrays = {n: array(n, v) for n, v in cols.items()}
    table = pa.table(arrays)
    if metadata:
        table = table.replace_schema_metadata({str(k): str(v) for k, v in metadata.items()})
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    return write_bytes_atomic(path, sink.getvalue().to_pybytes())
