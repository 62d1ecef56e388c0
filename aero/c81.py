"""C-81 airfoil tables: reader, writer, interpolation, inverse lookup, summary and plot.

The format (MBDyn manual, "C81 Data"; the rotorcraft codes' C-81 deck), one table each for
CL, CD and CM, every table with its own Mach and alpha grids::

    title (A30), NML NAL NMD NAD NMM NAM (6I2, columns 31-42)
    M(1..NML)                     7X,9F7.0        continuation lines of 9, 7 blanks first
    AL(i) CL(i,1..NML)            10F7.0/(7X,9F7.0)   for i = 1..NAL
    ... the same for CD (NMD, NAD) and CM (NMM, NAM)

Fields are fixed 7-column slots, so numbers may touch (``-1.161-1.161``). Alpha is in
degrees in the file, strictly increasing, spanning at most 360 degrees (usually -180 to
180). Lines before the header (a preamble) are skipped: the header is the first line
whose columns 31-42 hold six right-justified I2 counts and whose next line starts with
7 blanks. The reader is strict where Fortran would be lenient, so that a wrong count or a
missing line is reported where it happens: blank or non-numeric fields, non-blank 7X
columns and anything after the last field of a line are errors. Every problem raises
:class:`C81FormatError` naming the file, line, column and what was expected.

The writer puts each value in 7 columns as the shortest decimal that reads back as the
same double; a value with no such 7-character form is written as the nearest one. Reading
what was written therefore reproduces it bit for bit, and writing a table that was read
reproduces its numbers exactly.

Interpolation (:meth:`C81Table.coefficients`) is bilinear in alpha and Mach, clamped in
Mach, and periodic in alpha: alpha (radians) is wrapped into [alpha_1, alpha_1 + 2 pi)
(that is [-pi, pi) for the usual table starting at -180 deg) and a table that does not
close the circle is interpolated linearly across the gap from its last angle to its first.
A table whose first and last angles are 360 deg apart must hold the same values at both.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numba import njit, types

__all__ = [
    "C81FormatError",
    "C81Summary",
    "C81Table",
    "format_c81",
    "parse_c81",
    "plot_c81",
    "read_c81",
    "summarize",
    "write_c81",
]

WIDTH = 7  # F7.0: every field is 7 columns
PER_LINE = 9  # values after the 7-column lead (alpha or 7X) on every line
_COEFFICIENTS = ("cl", "cd", "cm")
_COUNT = re.compile(r"[ 0-9][0-9]")
# Fortran F input: optional sign, digits with an optional point, optional exponent
# (E or D, or a bare signed exponent as in 1.5-3 = 1.5e-3).
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eEdD][+-]?\d+|[+-]\d+)?")


class C81FormatError(ValueError):
    """A malformed C-81 file: ``source``, 1-based ``line`` and ``column``, ``expected``."""

    def __init__(self, source, line, column, expected, found=None):
        self.source, self.line, self.column = str(source), line, column
        self.expected, self.found = expected, found
        where = f"{self.source}, line {line}, column {column}"
        tail = "" if found is None else f", found {found!r}"
        super().__init__(f"{where}: expected {expected}{tail}")


# ----------------------------------------------------------------------------- table


@dataclass(frozen=True, eq=False)
class C81Table:
    """One airfoil: three coefficient tables, each ``values[i_alpha, i_mach]``.

    Arrays are stored as read-only float64 copies; alpha grids in degrees as in the file.
    """

    title: str
    mach_cl: np.ndarray
    alpha_cl_deg: np.ndarray
    cl: np.ndarray
    mach_cd: np.ndarray
    alpha_cd_deg: np.ndarray
    cd: np.ndarray
    mach_cm: np.ndarray
    alpha_cm_deg: np.ndarray
    cm: np.ndarray
    _alpha_rad: tuple = field(init=False, repr=False)

    def __post_init__(self):
        for name in _COEFFICIENTS:
            mach, alpha, values = (
                _frozen(getattr(self, f"mach_{name}")),
                _frozen(getattr(self, f"alpha_{name}_deg")),
                _frozen(getattr(self, name)),
            )
            problem = _grid_problem(name.upper(), mach, alpha, values)
            if problem is not None:
                _, _, expected, found = problem
                raise ValueError(f"C81Table: expected {expected}, found {found!r}")
            object.__setattr__(self, f"mach_{name}", mach)
            object.__setattr__(self, f"alpha_{name}_deg", alpha)
            object.__setattr__(self, name, values)
        rad = tuple(np.deg2rad(getattr(self, f"alpha_{n}_deg")) for n in _COEFFICIENTS)
        object.__setattr__(self, "_alpha_rad", rad)

    def grid(self, name):
        """(mach, alpha_deg, values) of coefficient ``name`` in {"cl", "cd", "cm"}."""
        if name not in _COEFFICIENTS:
            raise KeyError(f"coefficient {name!r}: expected one of {_COEFFICIENTS}")
        mach, alpha = getattr(self, f"mach_{name}"), getattr(self, f"alpha_{name}_deg")
        return mach, alpha, getattr(self, name)

    def coefficients(self, alpha, mach):
        """(cl, cd, cm) at angle of attack ``alpha`` [rad] and Mach number ``mach``.

        Any broadcastable shapes; three arrays of the broadcast shape (0-d for scalars), so
        a table is an ``aero.airfoil.Airfoil``. Bilinear, clamped in Mach, periodic in
        alpha (see the module docstring); NaN or infinite alpha, or NaN Mach, gives NaN.
        """
        return self._lookup(alpha, mach, False)[0]

    def coefficients_and_slopes(self, alpha, mach):
        """((cl, cd, cm), d/d alpha [1/rad], d/d Mach): the exact slopes of the interpolant on
        the cell the lookup picks, 0 in Mach where clamped (docs/theory/section_jacobian.md)."""
        return self._lookup(alpha, mach, True)

    def _lookup(self, alpha, mach, slopes: bool):
        a, m, shape = _flat_pair(alpha, mach)
        v = np.empty((3, 3 if slopes else 1, a.size))  # [coefficient, value/slopes, point]
        for k, name in enumerate(_COEFFICIENTS):
            grid = self._alpha_rad[k], getattr(self, f"mach_{name}"), getattr(self, name)
            bilinear_lookup(*grid, a, m, v[k])
        return tuple(tuple(_shaped(v[k, r], shape) for k in range(3)) for r in range(v.shape[1]))

    def alpha_from_cl(self, cl, mach):
        """Angle of attack [rad] on the attached branch with lift coefficient ``cl``.

        The branch, at the given Mach (bilinear in Mach as :meth:`coefficients`), starts at
        the CL grid angle nearest 0 deg and extends up while CL strictly increases and down
        while it strictly decreases: it runs from the CL minimum to the CL maximum around
        zero lift, where the inverse is unique. ``cl`` beyond the branch is clamped to its
        ends (the angles of CLmin and CLmax). Broadcasts like :meth:`coefficients`.
        """
        c, m, shape = _flat_pair(cl, mach)
        res = np.empty(c.size)
        start = int(np.argmin(np.abs(self.alpha_cl_deg)))
        _alpha_from_cl(self._alpha_rad[0], self.mach_cl, self.cl, start, c, m, res)
        return _shaped(res, shape)


def _frozen(value):
    arr = np.array(value, dtype=np.float64, order="C", copy=True)
    arr.setflags(write=False)
    return arr


def _grid_problem(name, mach, alpha, values):
    """None, or (kind, index, expected, found) for the first inconsistency of one block."""
    if mach.ndim != 1 or alpha.ndim != 1 or mach.size == 0 or alpha.size == 0:
        return "shape", 0, "non-empty 1-D Mach and alpha grids", f"{mach.shape}, {alpha.shape}"
    if values.shape != (alpha.size, mach.size):
        return (
            "shape",
            0,
            f"{name} of shape (n_alpha, n_mach) = {alpha.shape + mach.shape}",
            values.shape,
        )
    for label, arr in (("Mach", mach), ("alpha", alpha), (name, values)):
        bad = np.flatnonzero(~np.isfinite(arr.ravel()))
        if bad.size:
            return "finite", int(bad[0]), f"finite {label} values", float(arr.ravel()[bad[0]])
    if mach[0] < 0.0:
        return "Mach", 0, "Mach numbers >= 0", float(mach[0])
    for label, arr in (("Mach", mach), ("alpha", alpha)):
        step = np.flatnonzero(np.diff(arr) <= 0.0)
        if step.size:
            i = int(step[0]) + 1
            return label, i, f"strictly increasing {name} {label}", f"{arr[i]} after {arr[i - 1]}"
    span = alpha[-1] - alpha[0]
    if span > 360.0:
        return "alpha", alpha.size - 1, "alpha spanning at most 360 deg", f"{span} deg"
    if span == 360.0 and not np.array_equal(values[0], values[-1]):
        expected = f"equal {name} rows at alpha = {alpha[0]} and {alpha[-1]} deg (the same angle)"
        return "alpha", alpha.size - 1, expected, "different values"
    return None


def _flat_pair(x, y):
    x, y = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
    return np.ascontiguousarray(x).ravel(), np.ascontiguousarray(y).ravel(), x.shape


def _shaped(res, shape):
    return res.reshape(shape)  # 0-d for scalar input, as aero.airfoil.Airfoil returns


# --------------------------------------------------------------------------- kernels

_TWO_PI = 2.0 * math.pi
_IN1 = types.Array(types.float64, 1, "C", readonly=True)  # writable arrays convert
_IN2 = types.Array(types.float64, 2, "C", readonly=True)
_OUT = types.float64[::1]


@njit(cache=True)
def _mach_weight(mach_grid, m):
    """(j, s): value = (1 - s) v[:, j] + s v[:, j + 1], clamped to the grid ends."""
    k = mach_grid.size
    if k == 1 or m <= mach_grid[0]:
        return 0, 0.0
    if m >= mach_grid[k - 1]:
        return k - 2, 1.0
    j = np.searchsorted(mach_grid, m, side="right") - 1
    return j, (m - mach_grid[j]) / (mach_grid[j + 1] - mach_grid[j])


@njit(cache=True)
def _alpha_segment(grid, a):
    """(i0, i1, t) with alpha wrapped into [grid[0], grid[0] + 2 pi); i1 = 0 across the gap."""
    n = grid.size
    lo = grid[0]
    if a < lo or a >= lo + _TWO_PI:
        a = lo + (a - lo) % _TWO_PI
        if a >= lo + _TWO_PI:  # round-off of the wrap
            a = lo
    if a >= grid[n - 1]:
        gap = lo + _TWO_PI - grid[n - 1]
        return n - 1, 0, (a - grid[n - 1]) / gap if gap > 0.0 else 0.0
    i = np.searchsorted(grid, a, side="right") - 1
    return i, i + 1, (a - grid[i]) / (grid[i + 1] - grid[i])


@njit(types.void(_IN1, _IN1, _IN2, _IN1, _IN1, types.float64[:, ::1]), cache=True)
def bilinear_lookup(alpha_grid, mach_grid, values, alpha, mach, out):
    """out[0, p] = bilinear table value at (alpha[p] rad, mach[p]); with 3 rows of ``out``
    also its d/d alpha and d/d Mach on the evaluated cell (SJ-7; the alpha cell across the
    gap from the last angle to the first is 2 pi - span wide), 0 where Mach is clamped."""
    k = mach_grid.size
    for p in range(alpha.size):
        a, m = alpha[p], mach[p]
        if not math.isfinite(a) or m != m:
            out[:, p] = math.nan
            continue
        i0, i1, t = _alpha_segment(alpha_grid, a)
        j, s = _mach_weight(mach_grid, m)
        j1 = min(j + 1, k - 1)
        v00, v10, v01, v11 = values[i0, j], values[i1, j], values[i0, j1], values[i1, j1]
        out[0, p] = (1.0 - s) * ((1.0 - t) * v00 + t * v10) + s * ((1.0 - t) * v01 + t * v11)
        if out.shape[0] == 1:
            continue
        width = alpha_grid[i1] - alpha_grid[i0] if i1 else alpha_grid[0] + _TWO_PI - alpha_grid[-1]
        out[1, p] = ((1.0 - s) * (v10 - v00) + s * (v11 - v01)) / width if width > 0.0 else 0.0
        dm = mach_grid[j1] - mach_grid[j] if k > 1 and mach_grid[0] <= m < mach_grid[-1] else 0.0
        out[2, p] = ((1.0 - t) * (v01 - v00) + t * (v11 - v10)) / dm if dm > 0.0 else 0.0


@njit(types.void(_IN1, _IN1, _IN2, types.int64, _IN1, _IN1, _OUT), cache=True)
def _alpha_from_cl(alpha_grid, mach_grid, values, start, cl, mach, out):
    """out[p] = alpha [rad] on the attached branch with CL = cl[p] at mach[p]."""
    n, k = alpha_grid.size, mach_grid.size
    col = np.empty(n)
    for p in range(cl.size):
        c, m = cl[p], mach[p]
        if c != c or m != m:
            out[p] = math.nan
            continue
        j, s = _mach_weight(mach_grid, m)
        j1 = min(j + 1, k - 1)
        for i in range(n):
            col[i] = (1.0 - s) * values[i, j] + s * values[i, j1]
        hi = start
        while hi + 1 < n and col[hi + 1] > col[hi]:
            hi += 1
        lo = start
        while lo > 0 and col[lo - 1] < col[lo]:
            lo -= 1
        if c <= col[lo]:
            out[p] = alpha_grid[lo]
        elif c >= col[hi]:
            out[p] = alpha_grid[hi]
        else:
            i = lo
            while col[i + 1] < c:
                i += 1
            t = (c - col[i]) / (col[i + 1] - col[i])
            out[p] = (1.0 - t) * alpha_grid[i] + t * alpha_grid[i + 1]


# ---------------------------------------------------------------------------- reader


class _Deck:
    """Lines of a C-81 file with a cursor; every check raises C81FormatError."""

    def __init__(self, text, source):
        self.source = source
        self.lines = [ln[:-1] if ln.endswith("\r") else ln for ln in text.split("\n")]
        if self.lines and self.lines[-1] == "":
            self.lines.pop()
        self.pos = 0  # index of the next line

    def error(self, line, column, expected, found=None):
        return C81FormatError(self.source, line, column, expected, found)

    def next(self, what):
        if self.pos >= len(self.lines):
            raise self.error(len(self.lines) + 1, 1, what, "end of file")
        self.pos += 1
        return self.pos, self.lines[self.pos - 1]

    def number(self, line_no, text, col, what):
        """The F7.0 field starting at 1-based column ``col``."""
        raw = text[col - 1 : col - 1 + WIDTH]
        word = raw.strip(" ")
        if not word:
            found = "end of line" if len(text) < col else "blanks"
            raise self.error(line_no, col, f"{what} (F7.0)", found)
        if not _NUMBER.fullmatch(word):
            raise self.error(line_no, col, f"{what} (F7.0)", raw)
        word = word.replace("d", "e").replace("D", "e")
        if "e" not in word.lower():
            word = re.sub(r"(?<=[\d.])([+-])", r"e\1", word)
        value = float(word)
        if not math.isfinite(value):
            raise self.error(line_no, col, f"{what} (F7.0) within the range of a double", raw)
        return value

    def blank(self, line_no, text, first, last, what):
        """Columns first..last (1-based, inclusive; last=None: to the end) must be blank."""
        raw = text[first - 1 : last]
        if raw.strip(" "):
            offset = len(raw) - len(raw.lstrip(" "))
            raise self.error(line_no, first + offset, what, raw.strip(" "))

    def values(self, n, lead, what):
        """n values in lines of 9 after a 7-column lead; lead(line_no, text) checks it."""
        out = []
        while len(out) < n:
            line_no, text = self.next(f"a line of {what}")
            lead(line_no, text)
            count = min(PER_LINE, n - len(out))
            for k in range(count):
                out.append(
                    self.number(
                        line_no, text, WIDTH * (k + 1) + 1, f"{what}, value {len(out) + 1} of {n}"
                    )
                )
            after = WIDTH * (count + 1) + 1
            self.blank(line_no, text, after, None, f"end of line after {count} values of {what}")
        return out, line_no


def _find_header(deck):
    """Index of the header line (see the module docstring), or raise."""
    candidates = []
    for idx, text in enumerate(deck.lines):
        counts = text[30:42]
        if len(counts) == 12 and all(_COUNT.fullmatch(counts[i : i + 2]) for i in range(0, 12, 2)):
            following = deck.lines[idx + 1] if idx + 1 < len(deck.lines) else None
            if following is None or following[:WIDTH].strip(" ") == "":
                return idx
            candidates.append(idx)
    if candidates:
        return candidates[0]
    raise deck.error(
        1,
        31,
        "a C-81 header line: title (A30) then NML NAL NMD NAD NMM NAM as 6I2 in columns 31-42",
        f"none in {len(deck.lines)} lines",
    )


def parse_c81(text, source="<string>"):
    """C81Table from the text of a C-81 file; ``source`` names it in error messages."""
    deck = _Deck(text, source)
    deck.pos = _find_header(deck)
    line_no, header = deck.next("the header")
    counts = [int(header[30 + 2 * i : 32 + 2 * i]) for i in range(6)]
    deck.blank(line_no, header, 43, None, "end of the header after column 42")
    labels = ("NML", "NAL", "NMD", "NAD", "NMM", "NAM")
    for i, (label, value) in enumerate(zip(labels, counts, strict=True)):
        if value < 1:
            raise deck.error(line_no, 31 + 2 * i, f"a positive count {label} (I2)", value)
    blocks = {}
    for b, name in enumerate(_COEFFICIENTS):
        blocks[name] = _read_block(deck, name.upper(), counts[2 * b], counts[2 * b + 1])
    while deck.pos < len(deck.lines):
        line_no, text = deck.next("end of file")
        deck.blank(line_no, text, 1, None, f"end of file after the CM table (NAM = {counts[5]})")
    try:
        return C81Table(header[:30].strip(), *[x for n in _COEFFICIENTS for x in blocks[n]])
    except ValueError as exc:  # pragma: no cover - the block checks come first
        raise deck.error(deck.pos, 1, f"a consistent table ({exc})") from exc


def _read_block(deck, name, n_mach, n_alpha):
    """(mach, alpha_deg, values) of one coefficient; checks grids with line numbers."""

    def lead_blank(what):
        def check(line_no, text):
            deck.blank(line_no, text, 1, WIDTH, f"7 blank columns (7X) {what}")

        return check

    mach, mach_line = deck.values(
        n_mach, lead_blank(f"before the {name} Mach numbers"), f"{name} Mach numbers"
    )
    rows, alpha, row_lines = [], [], []
    for i in range(n_alpha):
        row = f"{name} row {i + 1} of {n_alpha}"
        holder = {}

        def lead(line_no, text, row=row, holder=holder):
            if "alpha" not in holder:
                holder["alpha"] = deck.number(line_no, text, 1, f"alpha of {row}")
                holder["line"] = line_no
            else:
                deck.blank(
                    line_no, text, 1, WIDTH, f"7 blank columns (7X) of a continuation line of {row}"
                )

        values, _ = deck.values(n_mach, lead, row)
        rows.append(values)
        alpha.append(holder["alpha"])
        row_lines.append(holder["line"])
    mach_arr, alpha_arr, values_arr = np.array(mach), np.array(alpha), np.array(rows)
    problem = _grid_problem(name, mach_arr, alpha_arr, values_arr)
    if problem is not None:
        kind, index, expected, found = problem
        if kind == "Mach":
            first = mach_line - (n_mach - 1) // PER_LINE
            line, col = first + index // PER_LINE, 1 + WIDTH * (1 + index % PER_LINE)
        else:
            line, col = row_lines[min(index, n_alpha - 1)], 1
        raise deck.error(line, col, expected, found)
    return mach_arr, alpha_arr, values_arr


def read_c81(path):
    """C81Table from a C-81 file (decoded byte for byte, so columns are bytes)."""
    path = Path(path)
    return parse_c81(path.read_bytes().decode("latin-1"), source=str(path))


# ---------------------------------------------------------------------------- writer


def _field(x):
    """x in 7 columns, right-justified: the shortest exact form, else the nearest."""
    x = float(x)
    if not math.isfinite(x) or abs(x) >= 1e100:
        raise ValueError(f"cannot write {x!r} in a 7-column C-81 field (finite, |x| < 1e100)")
    candidates = []
    for d in range(WIDTH):
        s = f"{x:.{d}f}"
        s = s.replace("0.", ".", 1) if s.startswith(("0.", "-0.")) and "." in s else s
        candidates.append(s if "." in s else s + ".")
    if x == int(x) and len(f"{x:.0f}") == WIDTH:
        candidates.append(f"{x:.0f}")  # 7 digits: F7.0 reads an integer without a point
    for m in range(WIDTH - 1):
        mant, exp = f"{x:.{m}e}".split("e")
        candidates.append(f"{mant}e{int(exp)}")
    fits = [c for c in candidates if len(c) <= WIDTH and math.isfinite(float(c))]
    exact = [c for c in fits if float(c) == x]
    best = min(exact, key=len) if exact else min(fits, key=lambda c: (abs(float(c) - x), len(c)))
    return best.rjust(WIDTH)


def format_c81(table):
    """The C-81 text of ``table`` (see the module docstring for the number format)."""
    title = table.title
    if len(title) > 30 or "\n" in title or not title.isascii():
        raise ValueError(f"C-81 title {title!r}: expected at most 30 ASCII characters on one line")
    counts = []
    for name in _COEFFICIENTS:
        mach, alpha, _ = table.grid(name)
        for label, n in (("Mach", mach.size), ("alpha", alpha.size)):
            if n > 99:
                raise ValueError(f"{name.upper()} has {n} {label} values; the I2 header allows 99")
        counts += [mach.size, alpha.size]
    lines = [f"{title:<30}" + "".join(f"{n:2d}" for n in counts)]
    for name in _COEFFICIENTS:
        mach, alpha, values = table.grid(name)
        lines += _chunks(" " * WIDTH, mach)
        for a, row in zip(alpha, values, strict=True):
            lines += _chunks(_field(a), row)
    return "\n".join(lines) + "\n"


def _chunks(lead, values):
    """Lines of 9 fields; the first after ``lead``, continuations after 7 blanks."""
    out = []
    for k in range(0, len(values), PER_LINE):
        head = lead if k == 0 else " " * WIDTH
        out.append(head + "".join(_field(v) for v in values[k : k + PER_LINE]))
    return out


def write_c81(table, path):
    """Write ``table`` as a C-81 file (ASCII)."""
    Path(path).write_text(format_c81(table), encoding="ascii")


# --------------------------------------------------------------------- summary, plot


@dataclass(frozen=True, eq=False)
class C81Summary:
    """Lift characteristics per CL Mach number (angles in radians)."""

    title: str
    grids: dict  # coefficient -> (n_mach, n_alpha, alpha_min_deg, alpha_max_deg)
    mach: np.ndarray
    lift_slope: np.ndarray  # dCL/dalpha [1/rad], least squares over fit_range_deg
    alpha_zero_lift: np.ndarray  # on the attached branch
    cl_max: np.ndarray  # end of the attached branch
    alpha_cl_max: np.ndarray
    cl_min: np.ndarray
    alpha_cl_min: np.ndarray
    fit_range_deg: tuple

    def text(self):
        """Human-readable summary."""
        lo, hi = self.fit_range_deg
        out = [self.title or "(untitled)"]
        for name, (nm, na, a0, a1) in self.grids.items():
            out.append(f"{name.upper()}: {nm} Mach x {na} alpha, alpha {a0:g} to {a1:g} deg")
        out.append(
            f"lift slope: least squares over {lo:g} to {hi:g} deg; CLmax/CLmin: attached branch"
        )
        out.append("  Mach  dCL/da [1/rad]  alpha0 [deg]   CLmax  at [deg]   CLmin  at [deg]")
        for k, m in enumerate(self.mach):
            out.append(
                f"{m:6.3f}  {self.lift_slope[k]:14.3f}  {np.rad2deg(self.alpha_zero_lift[k]):12.2f}"
                f"  {self.cl_max[k]:6.3f}  {np.rad2deg(self.alpha_cl_max[k]):8.2f}"
                f"  {self.cl_min[k]:6.3f}  {np.rad2deg(self.alpha_cl_min[k]):8.2f}"
            )
        return "\n".join(out)


def summarize(table, fit_range_deg=(-3.0, 3.0), n_fit=25):
    """C81Summary of ``table``; the lift slope fits CL at n_fit angles over fit_range_deg."""
    lo, hi = fit_range_deg
    if not lo < hi:
        raise ValueError(f"fit_range_deg {fit_range_deg}: expected (low, high) with low < high")
    mach = table.mach_cl
    a_fit = np.deg2rad(np.linspace(lo, hi, n_fit))
    cl_fit = table.coefficients(a_fit[:, None], mach[None, :])[0]
    slope = np.polyfit(a_fit, cl_fit, 1)[0]
    alpha0 = table.alpha_from_cl(np.zeros_like(mach), mach)
    a_max = table.alpha_from_cl(np.full_like(mach, np.inf), mach)
    a_min = table.alpha_from_cl(np.full_like(mach, -np.inf), mach)
    grids = {}
    for name in _COEFFICIENTS:
        m, a, _ = table.grid(name)
        grids[name] = (m.size, a.size, float(a[0]), float(a[-1]))
    return C81Summary(
        title=table.title,
        grids=grids,
        mach=mach.copy(),
        lift_slope=np.atleast_1d(slope),
        alpha_zero_lift=alpha0,
        cl_max=table.coefficients(a_max, mach)[0],
        alpha_cl_max=a_max,
        cl_min=table.coefficients(a_min, mach)[0],
        alpha_cl_min=a_min,
        fit_range_deg=(float(lo), float(hi)),
    )


def plot_c81(table, path, alpha_range_deg=(-180.0, 180.0)):
    """PNG of CL, CD and CM against alpha for every Mach number of each table."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 10.0), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(3, 1, sharex=True)
    for ax, name in zip(axes, _COEFFICIENTS, strict=True):
        mach, alpha, values = table.grid(name)
        keep = (alpha >= alpha_range_deg[0]) & (alpha <= alpha_range_deg[1])
        for j, m in enumerate(mach):
            ax.plot(alpha[keep], values[keep, j], marker=".", ms=3, lw=1, label=f"M = {m:g}")
        ax.set_ylabel(name.upper())
        ax.grid(True, lw=0.3)
    axes[0].legend(fontsize=7, ncol=2)
    axes[0].set_title(table.title or "C-81 table")
    axes[-1].set_xlabel("alpha_deg")
    path = Path(path)
    if not path.suffix:  # matplotlib writes PNG by default; say the file it writes
        path = path.with_name(path.name + ".png")
    fig.savefig(path, dpi=110)
    return path
