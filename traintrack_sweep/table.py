"""The results table of a study: one row per run (case, parameters, metrics, status, error, wall
time), kept on disk as Parquet (and CSV on request), always replaced atomically so that an
interrupted study leaves the last complete table and a rerun can skip what it holds."""

import math
import os
import time

import pandas as pd

STATUS_COLUMNS = ["status", "error", "wall_s", "key"]


class ResultTable:
    def __init__(self, path, study, keys, csv=False, flush_seconds=1.0):
        self.path = path
        self.csv = csv
        self.flush_seconds = flush_seconds
        self.order = {key: i for i, key in enumerate(keys)}
        self.columns = _columns(study)
        self.rows = {}
        self.stale = 0
        self._dirty = False
        self._last_flush = time.monotonic()

    def load(self):
        """Rows of an earlier run of this study; rows of cases that changed (or left) are dropped."""
        if not os.path.exists(self.path):
            return self
        for row in pd.read_parquet(self.path).to_dict("records"):
            if row.get("key") in self.order:
                self.rows[row["key"]] = row
            else:
                self.stale += 1
        return self

    def done(self, retry_failed=False):
        return {k for k, row in self.rows.items() if not (retry_failed and row["status"] != "ok")}

    def add(self, outcome):
        case = outcome.case
        row = {"case": case.name, **case.params, "stop_time": case.stop_time, **outcome.metrics,
               "status": outcome.status, "error": outcome.error, "wall_s": outcome.wall_s,
               "key": outcome.key}
        self.rows[outcome.key] = row
        self._dirty = True
        self.flush()

    def frame(self):
        """The table in the study's case order, every column present (NaN where a run has none)."""
        rows = [self.rows[k] for k in sorted(self.rows, key=self.order.get)]
        return pd.DataFrame.from_records(
            [{c: row.get(c, math.nan) for c in self.columns} for row in rows], columns=self.columns)

    def flush(self, force=False):
        """Rewrites the table at most every flush_seconds (a thousand short runs would otherwise
        spend their time rewriting it), and always when forced."""
        if not (self._dirty or force):
            return
        if not force and time.monotonic() - self._last_flush < self.flush_seconds:
            return
        frame = self.frame()
        _replace(self.path, lambda tmp: frame.to_parquet(tmp, index=False))
        if self.csv:
            _replace(os.path.splitext(self.path)[0] + ".csv", lambda tmp: frame.to_csv(tmp, index=False))
        self._dirty = False
        self._last_flush = time.monotonic()


def _columns(study):
    params = list(dict.fromkeys(k for case in study.cases for k in case.params))
    return ["case", *params, "stop_time", *(m.column for m in study.metrics), *STATUS_COLUMNS]


def _replace(path, write):
    """write(tmp) then rename over path: readers see the old file or the new one, never half."""
    directory, name = os.path.split(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    tmp = os.path.join(directory, f".{name}.tmp{os.getpid()}")
    write(tmp)
    os.replace(tmp, path)
