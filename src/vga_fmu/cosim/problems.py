"""Collecting a scenario's problems: one line each, naming the file, the key path and what is wrong.

A key may come from the scenario file, from a wiring file it names, or from an
override; :class:`Problems` tracks which file gave each key (the longest
recorded key-path prefix wins), so that a message names the file the user
has to edit.
"""

from __future__ import annotations

import math

from .signals import as_number
from .spec import GRID_TOL
from .yamlread import short


class ProblemsError(ValueError):
    """Base of the errors that list every problem found; ``problems`` holds one message each."""

    what = ":"  # the end of the heading line, after "N problem(s)"

    def __init__(self, problems: list[str]):
        self.problems = list(problems)
        n = len(self.problems)
        head = f"{n} problem{'s' if n != 1 else ''}{self.what}"
        super().__init__("\n".join([head] + [f"  {p}" for p in self.problems]))


class ScenarioError(ProblemsError):
    """A scenario that cannot run; ``problems`` holds one message per problem."""

    what = " in the scenario:"


class Problems:
    def __init__(self, default_file: str):
        self.default_file = default_file
        self.items: list[str] = []
        self._files: dict[str, str] = {}  # key-path prefix -> file that gave it
        self._overrides: list[tuple[str, str]] = []  # (key-path prefix, override key)
        self.broken: set = set()  # components already reported as invalid: references to them are skipped
        self.bad_records: set = set()  # record entries already reported
        self.time_ok = True  # stop time and step valid: grid checks make sense

    def file_for(self, prefix: str, file: str):
        """Keys at or under ``prefix`` come from ``file`` (unless a longer prefix says otherwise)."""
        self._files[prefix] = file

    def override_at(self, prefix: str, key: str):
        self._overrides.append((prefix, key))
        self.file_for(prefix, self.default_file)

    @staticmethod
    def _match(path, prefix):
        return path == prefix or path.startswith(prefix + ".") or path.startswith(prefix + "[")

    def file_of(self, path: str) -> str:
        """The file that gave the key at ``path``: that of its longest recorded prefix (``path`` itself,
        or ``path`` cut before a ``.`` or ``[``). Looked up prefix by prefix: the time grows with the
        key's length, not with the number of keys recorded (10^5 connections)."""
        files = self._files
        if path in files:
            return files[path]
        for i in range(len(path) - 1, 0, -1):
            if path[i] in ".[" and path[:i] in files:
                return files[path[:i]]
        return self.default_file

    def add(self, path: str, msg: str, file: str | None = None):
        if file is None:
            file = self.file_of(path)
        note = ""
        for prefix, key in self._overrides:
            if self._match(path, prefix):
                note = f" (value set by override {short(key)})"
        self.items.append(f"{file}: {path}: {msg}{note}")

    def __len__(self):
        return len(self.items)


class Grouped:
    """The problems of many entries of one list (a scenario's connections), each message once.

    Entries with the same problem (the same message from the same file: a target that does not
    exist, an input already fed) are reported once, at the first entry, with how many more have it
    and the first few of them; after :data:`MAX_GROUPS` distinct problems the rest are counted in one
    line. Stands in for :class:`Problems` (``add``; other attributes pass through) until
    :meth:`flush`.
    """

    MAX_GROUPS = 20
    SHOWN = 3

    def __init__(self, P: Problems, label: str):
        self.P, self.label = P, label
        self.groups: dict = {}  # (file, msg) -> paths

    def __getattr__(self, name):
        return getattr(self.P, name)

    def add(self, path: str, msg: str, file: str | None = None):
        if file is None:
            file = self.P.file_of(path)
        self.groups.setdefault((file, msg), []).append(path)

    def __len__(self):
        return len(self.P) + len(self.groups)

    def flush(self) -> None:
        items = list(self.groups.items())
        for (file, msg), paths in items[:self.MAX_GROUPS]:
            more = ""
            if len(paths) > 1:
                shown = ", ".join(paths[1:1 + self.SHOWN])
                more = (f" [and {len(paths) - 1} more with the same problem: {shown}"
                        f"{', ...' if len(paths) > 1 + self.SHOWN else ''}]")
            self.P.add(paths[0], msg + more, file=file)
        if len(items) > self.MAX_GROUPS:
            rest = items[self.MAX_GROUPS:]
            n = sum(len(p) for _, p in rest)
            self.P.add(self.label, f"{len(rest)} more distinct problems in {n} more entries, not listed "
                                   f"(the first {self.MAX_GROUPS} are above)", file=rest[0][0][0])
        self.groups = {}


def checked_number(value, path, P: Problems, positive=False) -> float | None:
    v = as_number(value)
    if v is None:
        P.add(path, f"must be a number, got {short(value)}")
        return None
    if not math.isfinite(v):
        P.add(path, f"must be a finite number, got {short(value)}")
        return None
    if positive and not v > 0:
        P.add(path, f"must be > 0, got {short(value)}")
        return None
    return v


def integer_ratio(a: float, b: float) -> int | None:
    """a / b if it is an integer (within a relative 1e-9), else None."""
    q = a / b
    if not math.isfinite(q):
        return None
    n = round(q)
    return int(n) if n >= 1 and abs(q - n) <= GRID_TOL * max(1.0, q) else None


def unknown_keys(doc: dict, allowed, path: str, P: Problems, what: str):
    for k in doc:
        if k not in allowed:
            k = str(k)[:80]
            P.add(f"{path}.{k}" if path else k,
                  f"unknown key (a {what} takes: {', '.join(allowed)})")
