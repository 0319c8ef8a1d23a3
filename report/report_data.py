"""Reading the analysis files of docs/analysis-files.md (no physics here: parsing only)."""
import csv
import math
import os

import numpy as np


class Skip(Exception):
    """A figure cannot be drawn; the message says why (it goes into the HTML)."""


class Table:
    """One CSV file: columns by name, numbers as float arrays, text columns as lists."""

    def __init__(self, path, header, columns, nrows):
        self.path = path
        self.name = os.path.basename(path)
        self.header = header
        self.columns = columns
        self.nrows = nrows

    def __len__(self):
        return self.nrows

    def col(self, name):
        if name not in self.columns:
            raise Skip("column `%s` missing in %s" % (name, self.name))
        return self.columns[name]

    def has(self, name):
        return name in self.columns

    def subset(self, mask):
        mask = np.asarray(mask, dtype=bool)
        cols = {}
        for k, v in self.columns.items():
            if isinstance(v, np.ndarray):
                cols[k] = v[mask]
            else:
                cols[k] = [x for x, m in zip(v, mask) if m]
        return Table(self.path, self.header, cols, int(mask.sum()))

    def speeds(self):
        """The distinct v0_m_s values, ascending."""
        v = self.col("v0_m_s")
        return sorted(set(float(x) for x in v if np.isfinite(x)))

    def for_speed(self, v0):
        return self.subset(same(self.col("v0_m_s"), v0))


def same(a, b):
    """Equality for identifiers written as floats (v0, t~) by the analysis."""
    return np.isclose(a, b, rtol=1e-9, atol=1e-12)


def _to_float(s):
    s = s.strip()
    if s == "" or s.lower() in ("nan", "null", "none", "-nan"):
        return math.nan
    return float(s)


def read_csv(path, text_columns=()):
    """Read one analysis CSV.  Raises Skip if the file is missing, empty or malformed."""
    name = os.path.basename(path)
    if not os.path.isfile(path):
        raise Skip("%s is missing" % name)
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
    except (OSError, UnicodeDecodeError) as e:
        raise Skip("%s could not be read (%s)" % (name, e))
    rows = [r for r in rows if r and any(c.strip() for c in r)]
    if not rows:
        raise Skip("%s is empty" % name)
    header = [h.strip() for h in rows[0]]
    body = rows[1:]
    if not body:
        raise Skip("%s has a header but no rows" % name)
    cols = {}
    for j, h in enumerate(header):
        vals = []
        for i, r in enumerate(body):
            if j >= len(r):
                raise Skip("%s line %d has %d fields, the header %d" % (name, i + 2, len(r), len(header)))
            vals.append(r[j].strip())
        if h in text_columns:
            cols[h] = vals
        else:
            try:
                cols[h] = np.array([_to_float(x) for x in vals], dtype=float)
            except ValueError as e:
                raise Skip("%s column `%s` is not numeric (%s)" % (name, h, e))
    return Table(path, header, cols, len(body))


class Analysis:
    """The DIR/analysis/ folder; CSVs are read once, on first use."""

    TEXT = {"fields.csv": ("file",), "slices.csv": ("file",)}

    def __init__(self, analysis_dir, summary):
        self.dir = analysis_dir
        self.summary = summary
        self._cache = {}

    def csv(self, name):
        if name not in self._cache:
            try:
                self._cache[name] = read_csv(os.path.join(self.dir, name), self.TEXT.get(name, ()))
            except Skip as e:
                self._cache[name] = e
        t = self._cache[name]
        if isinstance(t, Skip):
            raise t
        return t

    def path_of(self, listed):
        """A file named in fields.csv / slices.csv, relative to the analysis folder."""
        return listed if os.path.isabs(listed) else os.path.join(self.dir, listed)

    # --- summary.json helpers (values may be null)
    def inp(self, key):
        return num(self.summary.get("inputs", {}) or {}, key)

    def block(self, key):
        b = self.summary.get(key)
        return b if isinstance(b, dict) else {}


def num(d, key):
    """A number from a JSON object, or None (missing, null, not a number, not finite)."""
    if not isinstance(d, dict):
        return None
    v = d.get(key)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def cluster(values, tol=0.03):
    """Group nearly equal t~ values (a probe may record 0.6998 for one speed, 0.7003 for
    another).  Returns a list of (representative, [members]) in ascending order."""
    vals = sorted(set(float(v) for v in values if np.isfinite(v)))
    groups = []
    for v in vals:
        if groups and v - groups[-1][0] <= tol:
            groups[-1].append(v)
        else:
            groups.append([v])
    return [(g[len(g) // 2], g) for g in groups]


def pick_targets(groups, targets=(0.7, 1.0, 1.3), max_panels=6):
    """At most max_panels groups: all of them if few, else those nearest to the paper's t~."""
    if len(groups) <= max_panels:
        return groups
    chosen = []
    for t in targets:
        g = min(groups, key=lambda g: abs(g[0] - t))
        if g not in chosen:
            chosen.append(g)
    return sorted(chosen, key=lambda g: g[0])
