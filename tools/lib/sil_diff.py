"""Compares two SIL output directories (repetita-sil --out, tools/hil's controller
output): every number of summary.json and every column of trace.csv, as relative
differences. Issue 17 allows a change of numerics on purpose when the run's figures stay
within 1e-9 relative; this is the check (tools/sil-diff, tools/perf-report).

Relative difference of two figures a, b: |a - b| / max(|a|, |b|) (0 when both are 0).
A trace column is compared against its own scale: max_k |a_k - b_k| / max_k |a_k|, so a
voltage crossing zero does not read as an infinite relative change.
"""
import csv
import json
import math
from pathlib import Path


class DiffError(Exception):
    """A directory that is not a SIL output: names the file and what was expected."""


def _load_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except FileNotFoundError:
        raise DiffError(f"{path}: no such file (expected a SIL output directory with summary.json)")
    except json.JSONDecodeError as e:
        raise DiffError(f"{path}: not JSON: {e}")


def _flatten(obj, prefix=""):
    if isinstance(obj, dict):
        for k in sorted(obj):
            yield from _flatten(obj[k], f"{prefix}.{k}" if prefix else k)
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _flatten(v, f"{prefix}[{i}]")
    else:
        yield prefix, obj


def relative(a, b):
    if a == b:
        return 0.0
    if not (math.isfinite(a) and math.isfinite(b)):
        return math.inf
    return abs(a - b) / max(abs(a), abs(b))


def compare_summaries(before_dir, after_dir):
    """[(field, before, after, relative or None for non-numbers)] for every field of either
    summary.json; a field only one side has is reported with None on the other."""
    a = dict(_flatten(_load_json(Path(before_dir) / "summary.json")))
    b = dict(_flatten(_load_json(Path(after_dir) / "summary.json")))
    rows = []
    for k in sorted(set(a) | set(b)):
        x, y = a.get(k), b.get(k)
        numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (x, y))
        if numbers:
            rows.append((k, x, y, relative(float(x), float(y))))
        else:
            rows.append((k, x, y, None if x == y else math.inf))
    return rows


def _load_trace(path):
    try:
        with open(path, newline="", encoding="utf-8") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if not header:
                raise DiffError(f"{path}: empty (expected a header line)")
            cols = [[] for _ in header]
            for line_no, row in enumerate(reader, start=2):
                if len(row) != len(header):
                    raise DiffError(f"{path}: line {line_no} has {len(row)} fields, expected {len(header)}")
                for c, text in enumerate(row):
                    try:
                        cols[c].append(float(text))
                    except ValueError:
                        raise DiffError(f"{path}: line {line_no}, column {header[c]}: '{text}' is not a number")
            return header, cols
    except FileNotFoundError:
        raise DiffError(f"{path}: no such file")


def compare_traces(before_dir, after_dir):
    """[(column, scale-relative max difference, rows that differ, rows)]; None when
    neither directory has a trace.csv (a --no-trace run)."""
    pa, pb = Path(before_dir) / "trace.csv", Path(after_dir) / "trace.csv"
    if not pa.exists() and not pb.exists():
        return None
    ha, ca = _load_trace(pa)
    hb, cb = _load_trace(pb)
    if ha != hb:
        raise DiffError(f"{pb}: columns {','.join(hb)} differ from {pa}'s {','.join(ha)}")
    if len(ca[0]) != len(cb[0]):
        raise DiffError(f"{pb}: {len(cb[0])} rows, {pa} has {len(ca[0])}")
    rows = []
    for name, x, y in zip(ha, ca, cb):
        scale = max((abs(v) for v in x), default=0.0)
        worst = max((abs(u - v) for u, v in zip(x, y)), default=0.0)
        differ = sum(1 for u, v in zip(x, y) if u != v)
        rel = 0.0 if worst == 0.0 else (worst / scale if scale > 0.0 else math.inf)
        rows.append((name, rel, differ, len(x)))
    return rows


def worst_summary(rows):
    """The largest relative difference over the numeric and non-numeric fields."""
    return max((r for *_, r in rows if r is not None), default=0.0)
