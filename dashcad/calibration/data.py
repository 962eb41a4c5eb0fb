"""Reading calibration data: small numeric CSV tables with every problem named.

Rows are named by their line in the file (the header is line 1, so a spreadsheet shows the
same numbers). Every problem found is collected into one :class:`CalibrationDataError`,
which is a :class:`~dashcad.errors.DashcadError`: the CLI prints it and exits 2.
"""

from __future__ import annotations

import csv
import hashlib
import io
import math
import os
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from dashcad.errors import DashcadError

MAX_LISTED = 12  # lines named per problem before "... and N more"
MAX_BYTES = 16 << 20  # a calibration table: 400,000 rows of tracked angles; 20 x what synth writes at most


def lines_text(lines: Sequence[int]) -> str:
    """'line 4' / 'lines 4, 9 and 3 more'."""
    lines = list(lines)
    shown = ", ".join(str(r) for r in lines[:MAX_LISTED])
    more = f" and {len(lines) - MAX_LISTED} more" if len(lines) > MAX_LISTED else ""
    return f"line{'s' if len(lines) != 1 else ''} {shown}{more}"


@dataclass(frozen=True)
class DataProblem:
    """One problem: what is wrong, the lines of the file and the columns it concerns, and
    the group (e.g. a finger) when it concerns one."""

    what: str
    rows: tuple[int, ...] = ()
    columns: tuple[str, ...] = ()
    group: str | None = None

    def render(self) -> str:
        where = []
        if self.group is not None:
            where.append(self.group)
        if self.columns:
            where.append(f"column{'s' if len(self.columns) != 1 else ''} {', '.join(self.columns)}")
        if self.rows:
            where.append(lines_text(self.rows))
        return f"{'; '.join(where)}: {self.what}" if where else self.what


class CalibrationDataError(DashcadError, ValueError):
    """Calibration data that cannot be used; ``problems`` lists every problem found."""

    def __init__(self, problems: Sequence[DataProblem], source: str = "the data", fix: str = ""):
        self.problems = list(problems)
        self.source = source
        self.fix = fix
        super().__init__(self.render())

    def render(self) -> str:
        n = len(self.problems)
        head = f"{n} problem{'s' if n != 1 else ''} in {self.source}:"
        fix = [f"  fix:  {self.fix}"] if self.fix else []
        return "\n".join([head] + [f"  {p.render()}" for p in self.problems] + fix)

    @property
    def columns(self) -> set[str]:
        return {c for p in self.problems for c in p.columns}

    @property
    def rows(self) -> set[int]:
        return {r for p in self.problems for r in p.rows}


class ClampWarning(UserWarning):
    """Values clamped to their limits; the message names the lines."""


@dataclass(frozen=True)
class Table:
    """A CSV as read: header, records (cells as text) with their line numbers, where it came
    from and the sha256 of its bytes (the provenance a written calibration records)."""

    header: tuple[str, ...]
    records: tuple[tuple[str, ...], ...]
    lines: tuple[int, ...]
    label: str
    sha256: str

    def __len__(self) -> int:
        return len(self.records)


def read_table(source, label: str | None = None) -> Table:
    """A table from a path, ``"-"`` (stdin), an open stream or bytes. Blank lines are skipped."""
    if isinstance(source, bytes):
        raw, name = source, label or "the data"
    elif hasattr(source, "read"):
        got = source.read(MAX_BYTES + 1)
        raw = got.encode() if isinstance(got, str) else got
        name = label or getattr(source, "name", "the data")
    elif str(source) == "-":
        raw, name = sys.stdin.buffer.read(MAX_BYTES + 1), label or "stdin"
    else:
        try:
            with open(os.fspath(source), "rb") as fh:
                raw = fh.read(MAX_BYTES + 1)
        except OSError as e:
            raise DashcadError(f"cannot read {source}: {e.strerror}\n  fix:  check the path") from e
        name = label or os.fspath(source)
    if len(raw) > MAX_BYTES:
        raise CalibrationDataError([DataProblem(f"larger than {MAX_BYTES >> 20} MiB, more than any calibration "
                                                "needs")], name, "split the data, or give a sample of its rows")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise CalibrationDataError([DataProblem(f"not UTF-8 text (byte {e.start})")], name,
                                   "save the data as a UTF-8 CSV file") from e
    reader = csv.reader(io.StringIO(text))
    rows, lines = [], []
    try:
        for rec in reader:
            if any(c.strip() for c in rec):
                rows.append(tuple(c.strip() for c in rec))
                lines.append(reader.line_num)
    except csv.Error as e:  # a field over the csv module's limit (128 KiB), a NUL byte
        raise CalibrationDataError([DataProblem(f"not CSV ({e})", rows=(max(1, reader.line_num),))], name,
                                   "save the data as plain comma-separated values") from e
    if not rows:
        raise CalibrationDataError([DataProblem("no header and no rows")], name)
    return Table(rows[0], tuple(rows[1:]), tuple(lines[1:]), name, hashlib.sha256(raw).hexdigest())


def parse_number(s) -> tuple[float | None, str | None]:
    """(value, None), or (None, the kind of problem: empty, text, NaN, infinite)."""
    if isinstance(s, int | float | np.floating | np.integer) and not isinstance(s, bool):
        v = float(s)
    else:
        t = str(s).strip()
        if t == "":
            return None, "empty"
        try:
            v = float(t)
        except ValueError:
            return None, "text"
    if math.isnan(v):
        return None, "NaN"
    if math.isinf(v):
        return None, "infinite"
    return v, None


KIND_TEXT = {"empty": "empty cell", "text": "text in a number column", "NaN": "NaN", "infinite": "infinite value"}


def header_problems(header: Sequence[str], want: Sequence[str]) -> list[DataProblem]:
    out = []
    missing = [c for c in want if c not in header]
    extra = [c for c in header if c not in want]
    dup = sorted({c for c in header if list(header).count(c) > 1})
    if missing:
        out.append(DataProblem(f"missing (the columns are {','.join(want)})", columns=tuple(missing)))
    if extra:
        out.append(DataProblem(f"not a column of this data (remove or rename it; the columns are "
                               f"{','.join(want)})", columns=tuple(extra)))
    if dup:
        out.append(DataProblem("appears more than once", columns=tuple(dup)))
    return out


@dataclass(frozen=True)
class Columns:
    """Validated columns of a table: ``text`` (name -> values) and ``numbers`` (n, k) in
    the order asked for, with each row's line."""

    text: dict[str, tuple[str, ...]]
    numbers: np.ndarray
    lines: np.ndarray


def columns(table: Table, numeric: Sequence[str], text: Sequence[str] = (), text_check=None,
            collect: list | None = None) -> Columns:
    """Check the header has exactly ``text`` + ``numeric`` columns and every numeric cell is a
    finite number (and ``text_check(text columns, lines) -> problems`` of the text cells);
    raise CalibrationDataError naming every bad cell's lines and column. With ``collect``,
    the cells' problems are appended to it instead and the bad cells come back as NaN, so
    the caller's own checks (ranges) report with them, all together; a wrong header or no
    rows still raises at once."""
    want = tuple(text) + tuple(numeric)
    problems = header_problems(table.header, want)
    if problems:
        raise CalibrationDataError(problems, table.label)
    idx = {c: table.header.index(c) for c in want}
    bad: dict[tuple[str, str], list[int]] = {}
    ragged: list[int] = []
    texts: dict[str, list[str]] = {c: [] for c in text}
    vals, lines = [], []
    for line, rec in zip(table.lines, table.records, strict=True):
        if len(rec) != len(table.header):
            ragged.append(line)
            continue
        row = []
        for c in numeric:
            v, kind = parse_number(rec[idx[c]])
            if kind is not None:
                bad.setdefault((c, kind), []).append(line)
                v = math.nan
            row.append(v)
        for c in text:
            texts[c].append(rec[idx[c]])
        vals.append(row)
        lines.append(line)
    if ragged:
        problems.append(DataProblem(f"wrong number of fields (the header has {len(table.header)})",
                                    rows=tuple(ragged)))
    if text_check is not None and vals:
        problems += text_check(texts, np.array(lines, dtype=int))
    for (c, kind), rs in bad.items():
        problems.append(DataProblem(KIND_TEXT[kind], rows=tuple(rs), columns=(c,)))
    if not vals:
        raise CalibrationDataError(problems or [DataProblem("no data rows (only a header)")], table.label)
    if problems and collect is None:
        raise CalibrationDataError(problems, table.label)
    if collect is not None:
        collect += problems
    return Columns({c: tuple(v) for c, v in texts.items()}, np.array(vals, dtype=float).reshape(len(vals), -1),
                   np.array(lines, dtype=int))


def range_problems(values: np.ndarray, lines: np.ndarray, names: Sequence[str], lo, hi, what: str,
                   tol: float = 1e-9, shown: np.ndarray | None = None) -> list[DataProblem]:
    """A problem per column with values outside [lo, hi] (per column or scalars), naming
    the lines and one offending value (of ``shown``, the values as the user wrote them)."""
    V = np.asarray(values, dtype=float)
    S = V if shown is None else np.asarray(shown, dtype=float)
    lo = np.broadcast_to(np.asarray(lo, dtype=float), V.shape)
    hi = np.broadcast_to(np.asarray(hi, dtype=float), V.shape)
    out = []
    for k, c in enumerate(names):
        bad = np.where((V[:, k] < lo[:, k] - tol) | (V[:, k] > hi[:, k] + tol))[0]
        if len(bad):
            out.append(DataProblem(f"outside {what} (e.g. {S[bad[0], k]:g})", rows=tuple(int(r) for r in lines[bad]),
                                   columns=(c,)))
    return out


def to_csv(header: Iterable[str], rows: Iterable[Sequence], digits: int = 9) -> str:
    """CSV text; floats with ``digits`` significant digits."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(list(header))
    for r in rows:
        w.writerow([f"{x:.{digits}g}" if isinstance(x, float | np.floating) else x for x in r])
    return buf.getvalue()
