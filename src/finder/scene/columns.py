"""Compact columns of the frame table (``finder.scene.frames``): file paths and labels.

``PathColumn`` keeps one image stream's file names as a template over the frame index where the
names follow it (``color/{index:06d}.jpg``: no string per frame), else one string per frame;
``Labels`` keeps a small-vocabulary value per frame (room name, floor) as a code into its values.
"""

from __future__ import annotations

import re
from array import array
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

_NUMBERED = re.compile(r"^(.*?)(\d+)([^\d/]*)$")  # stem, frame number, extension (no folder after it)


class PathColumn:
    """One image stream's file per row: ``root / f"{head}{index:0{pad}d}{tail}"`` while every
    name follows the frame index (no string is stored), else one string per row (None: that frame
    has no file of this stream). Strings are relative to ``root`` (absolute ones stay absolute)."""

    __slots__ = ("root", "template", "strings")

    def __init__(self, root: Path | None, template: tuple[str, int, str] | None, strings: list[str | None] | None):
        self.root = root
        self.template = template
        self.strings = strings

    def value(self, row: int, index: int) -> str | None:
        if self.template is not None:
            head, pad, tail = self.template
            return f"{head}{index:0{pad}d}{tail}"
        assert self.strings is not None
        return self.strings[row]

    def path(self, row: int, index: int) -> Path | None:
        s = self.value(row, index)
        if s is None:
            return None
        return Path(s) if self.root is None else self.root / s

    def values(self, index: np.ndarray) -> list[str | None]:
        """Every row's string (for validation, which looks at every file once)."""
        if self.template is None:
            assert self.strings is not None
            return list(self.strings)
        head, pad, tail = self.template
        return [f"{head}{i:0{pad}d}{tail}" for i in index.tolist()]

    @property
    def complete(self) -> bool:
        """Every row has a file."""
        return self.template is not None or (self.strings is not None and None not in self.strings)

    def take(self, rows: np.ndarray) -> PathColumn:
        if self.template is not None:
            return PathColumn(self.root, self.template, None)
        assert self.strings is not None
        return PathColumn(self.root, None, [self.strings[r] for r in rows.tolist()])

    def append(self, value: str | None, index: int, indices: np.ndarray) -> None:
        """Add a row (``indices``: the frame indices of the rows so far). A name that follows the
        template costs nothing; the first that does not spells the rows out once."""
        if self.template is not None:
            head, pad, tail = self.template
            if value == f"{head}{index:0{pad}d}{tail}":
                return
            self.strings, self.template = self.values(indices), None
        assert self.strings is not None
        self.strings.append(value)

    def head(self, n: int) -> PathColumn:
        """The first ``n`` rows (a template is shared, strings copied: later appends are not seen)."""
        return PathColumn(self.root, self.template, None if self.strings is None else self.strings[:n])


class PathColumnBuilder:
    """Builds a PathColumn one row at a time, holding strings only once a name breaks the template."""

    def __init__(self, root: Path | None):
        self.root = root  # None: the strings are whole paths
        self.template: tuple[str, int, str] | None = None
        self.strings: list[str | None] | None = None
        self.indices = array("q")  # while templated: the rows' frame indices (to spell them out later)

    def _guess(self, value: str, index: int) -> tuple[str, int, str] | None:
        m = _NUMBERED.match(value)
        if not m or int(m.group(2)) != index:
            return None
        digits = m.group(2)
        pad = len(digits) if len(digits) > len(str(index)) else 0
        return m.group(1), pad, m.group(3)

    def add(self, value: str | None, index: int) -> None:
        if self.strings is not None:
            self.strings.append(value)
            return
        t = self.template
        if t is not None and value == f"{t[0]}{index:0{t[1]}d}{t[2]}":
            self.indices.append(index)
            return
        if t is None and not self.indices and value is not None:
            self.template = self._guess(value, index)
            if self.template is not None:
                self.indices.append(index)
                return
        # the template breaks (or never was): spell out the rows so far, then keep strings
        if t is not None:
            head, pad, tail = t
            self.strings = [f"{head}{i:0{pad}d}{tail}" for i in self.indices]
        else:
            self.strings = [None] * len(self.indices)
        self.template, self.indices = None, array("q")
        self.strings.append(value)

    def add_many(self, values: Sequence[str | None], indices: Sequence[int]) -> None:
        """``add`` of every value; a chunk that follows the template costs one list comparison."""
        if values and self.strings is None and self.template is None and not self.indices:
            self.add(values[0], indices[0])
            values, indices = values[1:], indices[1:]
        if self.strings is None and self.template is not None:
            head, pad, tail = self.template
            if list(values) == [f"{head}{i:0{pad}d}{tail}" for i in indices]:
                self.indices.extend(indices)
                return
        for v, i in zip(values, indices):
            self.add(v, i)

    def build(self) -> PathColumn:
        if self.strings is None and self.template is None:  # no row at all
            return PathColumn(self.root, None, [])
        return PathColumn(self.root, self.template, self.strings)


class Labels:
    """A column of small-vocabulary values (room names, floors): a code per row into ``values``,
    -1 for None."""

    __slots__ = ("codes", "values", "_code", "_buf", "_list", "_grow")

    def __init__(self, codes: np.ndarray, values: list[Any]):
        self.codes = codes
        self.values = values
        self._code = {v: i for i, v in enumerate(values)}
        self._buf: array | None = None  # codes being appended (``extend``), until ``frozen``
        self._list: list[Any] | None = None  # every row's value, made on the first read (a pointer a row)
        self._grow: np.ndarray | None = None  # ``append``'s buffer: codes is its first rows

    @classmethod
    def encode(cls, items: Iterable[Any]) -> Labels:
        return cls.empty().extend(items).frozen()

    @classmethod
    def empty(cls) -> Labels:
        """A column to ``extend`` (codes collect in a compact array until ``frozen``)."""
        return cls(np.zeros(0, dtype=np.int32), [])

    def extend(self, items: Iterable[Any]) -> Labels:
        """Append rows (before ``frozen``); raises TypeError for an unhashable value."""
        self._list = None
        if self._buf is None:
            self._buf = array("i", self.codes.tolist())
        code, add = self._code, self._buf.append
        for v in items:
            if v is None:
                add(-1)
                continue
            c = code.get(v)
            if c is None:
                c = code[v] = len(self.values)
                self.values.append(v)
            add(c)
        return self

    def frozen(self) -> Labels:
        """The column with its codes as a numpy array (what lookups index)."""
        if self._buf is not None:
            self.codes = np.frombuffer(self._buf, dtype=np.intc).astype(np.int32)
            self._buf = None
        return self

    def get(self, row: int) -> Any:
        if self._list is None:
            self._list = self.as_list()
        return self._list[row]

    def present(self) -> list[Any]:
        """The values some row holds (None excluded), in order of first appearance."""
        codes = self.codes[self.codes >= 0]
        _, first = np.unique(codes, return_index=True)
        return [self.values[c] for c in codes[np.sort(first)].tolist()]

    def set(self, row: int, value: Any) -> None:
        self._list = None
        if value is None:
            self.codes[row] = -1
            return
        if value not in self._code:
            self._code[value] = len(self.values)
            self.values.append(value)
        self.codes[row] = self._code[value]

    def as_list(self) -> list[Any]:
        """Every row's value (None for none)."""
        lut = [*self.values, None]  # code -1 picks the last entry
        return [lut[c] for c in self.codes.tolist()]

    def take(self, rows: np.ndarray) -> Labels:
        return Labels(self.codes[rows].copy(), list(self.values))

    def append(self, value: Any) -> None:
        """Add one row in amortised O(1): the codes live in a buffer that doubles when full."""
        n = len(self.codes)
        buf = self._grow
        if buf is None or n == len(buf):
            buf = np.empty(max(16, 2 * n), dtype=np.int32)
            buf[:n] = self.codes
            self._grow = buf
        code = -1
        if value is not None:
            code = self._code.get(value, len(self.values))
            if code == len(self.values):
                self._code[value] = code
                self.values.append(value)
        buf[n] = code
        self.codes = buf[: n + 1]
        if self._list is not None:
            self._list.append(value)

    def head(self, n: int) -> Labels:
        """The first ``n`` rows, read-only (a view of the codes: later appends are not seen)."""
        codes = self.codes[:n]
        codes.setflags(write=False)
        return Labels(codes, list(self.values))
