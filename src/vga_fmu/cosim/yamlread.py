"""Reading the YAML of scenarios, wirings, sweeps and ``--set`` values, safely.

One reader for every YAML this tool takes, so that each of them is refused the
same way, with one message naming the file and the key path, and never with a
traceback:

* the text must be UTF-8 (a binary or Latin-1 file is refused with the byte
  offset) and at most :data:`MAX_BYTES` long;
* YAML is safe-loaded (:class:`yaml.SafeLoader`: plain data only, no
  ``!!python/`` tags, nothing executed);
* nesting deeper than :data:`MAX_DEPTH` is refused while composing (no
  ``RecursionError`` on 5000 nested ``[``);
* aliases may reuse a value, but a document that would expand to more than
  :data:`MAX_NODES` values (an anchor bomb, "billion laughs") or that refers
  to itself is refused before anything is built from it;
* a key given twice in one mapping is refused (PyYAML takes the last one
  silently); ``<<`` merge keys still override, as YAML intends.

:func:`short` is the repr used in messages: bounded, so that a message never
expands a large or shared value.
"""

from __future__ import annotations

import reprlib
from pathlib import Path

import yaml
from yaml.nodes import MappingNode, ScalarNode, SequenceNode

#: largest YAML file read (bytes); a scenario is a few kB
MAX_BYTES = 16 * 1024 * 1024
#: deepest nesting of lists and mappings
MAX_DEPTH = 64
#: most values a document may have once its aliases are expanded
MAX_NODES = 1_000_000

_MERGE = "tag:yaml.org,2002:merge"


class YamlProblem(ValueError):
    """A YAML text that is refused: ``path`` is the key path (or ``(document)``), ``msg`` the reason."""

    def __init__(self, path: str, msg: str):
        self.path, self.msg = path, msg
        super().__init__(f"{path}: {msg}")


_REPR = reprlib.Repr()
_REPR.maxstring = 60
_REPR.maxother = 60
_REPR.maxlist = _REPR.maxtuple = _REPR.maxset = 6
_REPR.maxdict = 4
_REPR.maxlevel = 2


def short(value) -> str:
    """``repr(value)`` cut to a readable length (never expands a large or aliased value)."""
    try:
        return _REPR.repr(value)
    except Exception:  # noqa: BLE001 - a repr that fails is no reason to fail the message
        return f"<{type(value).__name__}>"


class _Bounded:
    """Bounds the nesting while composing (the composer recurses): mixed in before a loader's Composer."""

    _depth = 0

    def compose_node(self, parent, index):
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                mark = self.peek_event().start_mark
                raise YamlProblem("(document)", f"nested deeper than {MAX_DEPTH} levels at line "
                                                f"{mark.line + 1}, column {mark.column + 1} (limit {MAX_DEPTH})")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


class _Loader(_Bounded, yaml.SafeLoader):
    """SafeLoader with the bounded composer."""


if getattr(yaml, "__with_libyaml__", False):  # libyaml scans and parses; composing (bounded) stays here
    from yaml.composer import Composer
    from yaml.constructor import SafeConstructor
    from yaml.cyaml import CParser
    from yaml.resolver import Resolver

    class _CLoader(_Bounded, Composer, CParser, SafeConstructor, Resolver):
        """libyaml's event parser (C: about 10x faster on a 10^5-entry scenario) under the same bounded
        composer, duplicate-key and alias checks as :class:`_Loader`."""

        def __init__(self, stream):
            CParser.__init__(self, stream)
            Composer.__init__(self)
            SafeConstructor.__init__(self)
            Resolver.__init__(self)

    _LOADER = _CLoader
else:
    _LOADER = _Loader


def _key_text(node) -> str:
    return node.value if isinstance(node, ScalarNode) else f"<{node.id}>"


def _check_tree(root) -> None:
    """Refuse duplicate keys, self-reference and alias expansion beyond :data:`MAX_NODES`."""
    size: dict[int, int] = {}
    busy: set[int] = set()

    def walk(node, path: str) -> int:
        nid = id(node)
        if nid in size:
            return size[nid]
        if nid in busy:
            raise YamlProblem(path or "(document)", "an alias refers to a value that contains it "
                                                    "(a recursive structure)")
        busy.add(nid)
        n = 1
        if isinstance(node, SequenceNode):
            for i, child in enumerate(node.value):
                n += walk(child, f"{path}[{i}]")
                if n > MAX_NODES:
                    break
        elif isinstance(node, MappingNode):
            seen: dict = {}
            for knode, vnode in node.value:
                if knode.tag == _MERGE:
                    n += walk(vnode, path)
                    continue
                if isinstance(knode, ScalarNode):
                    k = (knode.tag, knode.value)
                    if k in seen:
                        kp = f"{path}.{knode.value}" if path else knode.value
                        raise YamlProblem(kp, f"key {short(knode.value)} is given twice (lines {seen[k]} and "
                                              f"{knode.start_mark.line + 1}); give each key once")
                    seen[k] = knode.start_mark.line + 1
                else:  # a key that is a list or a mapping (refused later: not hashable)
                    n += walk(knode, f"{path}.(key)" if path else "(key)")
                n += walk(vnode, f"{path}.{_key_text(knode)}" if path else _key_text(knode))
                if n > MAX_NODES:
                    break
        busy.discard(nid)
        if n > MAX_NODES:
            raise YamlProblem(path or "(document)",
                              f"expands to more than {MAX_NODES:,} values through its aliases (*name) "
                              f"(limit {MAX_NODES:,}; an anchor bomb?)")
        size[nid] = n
        return n

    walk(root, "")


def loads(text: str):
    """Parse one YAML document from ``text``: plain data, checked as the module docstring says.

    Raises :class:`YamlProblem` (never a YAML, recursion or memory error).
    """
    loader = _LOADER(text)
    try:
        try:
            node = loader.get_single_node()
            if node is None:
                return None
            _check_tree(node)
            return loader.construct_document(node)
        finally:
            loader.dispose()
    except YamlProblem:
        raise
    except yaml.YAMLError as e:
        raise YamlProblem("(document)", _yaml_error(e)) from None
    except RecursionError:
        raise YamlProblem("(document)", f"nested too deeply (limit {MAX_DEPTH} levels)") from None


def _yaml_error(e) -> str:
    mark = getattr(e, "problem_mark", None)
    at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    problem = getattr(e, "problem", None) or str(e)
    if "maximum nesting depth" in problem:  # libyaml's own bound (1000), beyond this reader's
        return f"nested deeper than {MAX_DEPTH} levels{at} (limit {MAX_DEPTH})"
    if isinstance(e, yaml.constructor.ConstructorError) and "tag" in problem:
        problem += " (YAML here is plain data: tags such as !!python/... are refused, nothing is executed)"
    return f"YAML syntax error{at}: {short(problem)[1:-1] if len(problem) > 200 else problem}"


def decode(data: bytes) -> str:
    """UTF-8 text of ``data`` (a BOM allowed); :class:`YamlProblem` for anything else."""
    if len(data) > MAX_BYTES:
        raise YamlProblem("(document)", f"{len(data):,} bytes: larger than the {MAX_BYTES:,} bytes a YAML "
                                        f"file here may have")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise YamlProblem("(document)", f"not UTF-8 text (byte 0x{data[e.start]:02x} at offset {e.start}): "
                                        f"a YAML file must be UTF-8 text") from None
    if "\x00" in text:
        raise YamlProblem("(document)", f"holds a NUL byte at offset {text.index(chr(0))}: a binary file, "
                                        f"not YAML text")
    return text


def read(path) -> object:
    """Read and parse the YAML file ``path``; :class:`OSError` if unreadable, else :class:`YamlProblem`."""
    from ..files import InputFileError, open_input

    p = Path(path)
    try:  # a regular file (not /dev/zero, not a FIFO nobody writes); its size is checked by decode()
        with open_input(p, 1 << 62, "YAML file") as fh:
            data = fh.read(MAX_BYTES + 1)
    except InputFileError as e:
        raise YamlProblem("(document)", e.reason) from None
    return loads(decode(data))
