"""The one YAML loader of the project: scenarios and robot configs are read through it.

What it guarantees, for any input (``docs/scenario-format.md``, "Reading YAML"):

- **bounded input**: a document is at most :data:`MAX_DOCUMENT_BYTES` (1 MB), read with at most
  that many bytes (``/dev/zero`` is refused, not read until memory runs out); nesting is at most
  :data:`MAX_DEPTH` levels; aliases expand to at most :data:`MAX_ALIAS_NODES` nodes in total
  (a "billion laughs" document is refused before anything is built);
- **YAML 1.2 core schema** for plain scalars: ``true``/``false`` only (``yes``, ``on`` stay
  text), ``null``/``~``/empty, decimal, ``0o`` and ``0x`` integers (``012`` is twelve),
  floats with or without a dot (``55e-3``), ``.inf`` and ``.nan``; no sexagesimal numbers;
- an integer too large for a float (400 digits) is kept as a :class:`HugeInt`, whose ``float()``
  is infinite and whose ``repr`` is short, so that the validator of the field says that the
  *field* must be a finite number;
- mappings remember the line of each key and their duplicated keys (:class:`LineMap`), lists
  the line of each item (:class:`LineList`);
- errors are :class:`YamlError` (a ``yaml.YAMLError``), one line of at most
  :data:`MAX_MESSAGE_CHARS` characters, with ``line`` set when known.
"""
from __future__ import annotations

import math
import os
import re
from typing import Any, Dict, List, Optional

import yaml

__all__ = ["YamlError", "HugeInt", "LineMap", "LineList", "load_yaml", "load_yaml_file",
           "one_line", "cut", "MAX_DOCUMENT_BYTES", "MAX_DEPTH", "MAX_ALIAS_NODES",
           "MAX_MESSAGE_CHARS"]

MAX_DOCUMENT_BYTES = 1 << 20
MAX_DEPTH = 64
MAX_ALIAS_NODES = 10_000
MAX_MESSAGE_CHARS = 200


def one_line(text: Any) -> str:
    """``text`` on one line (whitespace runs collapsed)."""
    return " ".join(str(text).split())


def cut(text: Any, limit: int = MAX_MESSAGE_CHARS) -> str:
    """``text`` on one line, at most ``limit`` characters (an ellipsis marks a cut)."""
    text = one_line(text)
    return text if len(text) <= limit else text[:max(limit - 3, 0)] + "..."


class YamlError(yaml.YAMLError):
    """A document that cannot be read: ``problem`` is the one-line reason, ``line`` the 1-based
    line when known (``problem_mark`` as PyYAML's errors, for code that reads those)."""

    def __init__(self, problem: str, line: Optional[int] = None, mark: Any = None):
        self.problem = cut(problem)
        self.line = line
        self.problem_mark = mark
        self.context = None
        super().__init__(self.problem)

    def __str__(self) -> str:
        return self.problem if self.line is None else f"line {self.line}: {self.problem}"


class HugeInt(int):
    """An integer beyond the range of a float: ``float()`` is infinite, ``repr`` is short."""

    def __float__(self) -> float:
        return math.inf if self > 0 else -math.inf

    def __repr__(self) -> str:
        digits = len(str(abs(int(self))))
        head = str(int(self))[:12]
        return f"{head}...({digits} digits)"

    __str__ = __repr__


class LineMap(dict):
    """A YAML mapping that remembers the line of each key and any duplicated key."""

    def __init__(self):
        super().__init__()
        self.line: Optional[int] = None
        self.key_lines: Dict[Any, int] = {}
        self.duplicates: List[Any] = []


class LineList(list):
    """A YAML sequence that remembers the line of each item."""

    def __init__(self):
        super().__init__()
        self.line: Optional[int] = None
        self.item_lines: List[int] = []


# What this loader returns dumps as plain YAML (yaml.safe_dump of a loaded document, e.g. a
# sweep's base scenario written back out).
yaml.SafeDumper.add_representer(LineMap, yaml.representer.SafeRepresenter.represent_dict)
yaml.SafeDumper.add_representer(LineList, yaml.representer.SafeRepresenter.represent_list)
yaml.SafeDumper.add_representer(HugeInt, lambda dumper, v: dumper.represent_int(int(v)))


# ---------------------------------------------------------------------------------------------
# YAML 1.2 core schema resolver

_INT_DEC = r"[-+]?[0-9]+"
_INT_OCT = r"0o[0-7]+"
_INT_HEX = r"0x[0-9a-fA-F]+"
_FLOAT = r"[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
_INF = r"[-+]?\.(?:inf|Inf|INF)"
_NAN = r"\.(?:nan|NaN|NAN)"


class _Resolver(yaml.resolver.BaseResolver):
    pass


_Resolver.add_implicit_resolver("tag:yaml.org,2002:bool",
                                re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF"))
_Resolver.add_implicit_resolver("tag:yaml.org,2002:null",
                                re.compile(r"^(?:~|null|Null|NULL|)$"), ["~", "n", "N", ""])
_Resolver.add_implicit_resolver("tag:yaml.org,2002:int",
                                re.compile(rf"^(?:{_INT_DEC}|{_INT_OCT}|{_INT_HEX})$"),
                                list("-+0123456789"))
_Resolver.add_implicit_resolver("tag:yaml.org,2002:float",
                                re.compile(rf"^(?:{_FLOAT}|{_INF}|{_NAN})$"), list("-+.0123456789"))
_Resolver.add_implicit_resolver("tag:yaml.org,2002:merge", re.compile(r"^<<$"), ["<"])


class _Constructor(yaml.constructor.SafeConstructor):
    pass


def _construct_int(loader, node) -> int:
    text = loader.construct_scalar(node).replace("_", "")
    sign = -1 if text.startswith("-") else 1
    body = text.lstrip("+-")
    if body.startswith("0o"):
        value = int(body[2:], 8)
    elif body.startswith("0x"):
        value = int(body[2:], 16)
    elif body.startswith("0b"):
        value = int(body[2:], 2)
    else:
        if len(body) > 4000:  # Python refuses longer decimal strings; the value is out of range
            return HugeInt(sign * 10 ** 400)
        value = int(body)
    value *= sign
    try:
        float(value)
    except OverflowError:
        return HugeInt(value)
    return value


def _construct_float(loader, node) -> float:
    text = loader.construct_scalar(node).replace("_", "").lower()
    if text.endswith(".inf"):
        return -math.inf if text.startswith("-") else math.inf
    if text.endswith(".nan"):
        return math.nan
    return float(text)


def _construct_map(loader, node):
    data = LineMap()
    yield data
    data.line = node.start_mark.line + 1
    loader.flatten_mapping(node)
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        try:
            hash(key)
        except TypeError:
            key = f"<{'a mapping' if isinstance(key, dict) else 'a list'} as a key>"
        value = loader.construct_object(value_node, deep=True)
        if key in data:
            data.duplicates.append(key)
        data[key] = value
        data.key_lines[key] = key_node.start_mark.line + 1


def _construct_seq(loader, node):
    data = LineList()
    yield data
    data.line = node.start_mark.line + 1
    for item in node.value:
        data.append(loader.construct_object(item, deep=True))
        data.item_lines.append(item.start_mark.line + 1)


def _construct_undefined(loader, node):
    raise YamlError(f"unsupported tag {cut(node.tag, 60)}", node.start_mark.line + 1,
                    node.start_mark)


_Constructor.add_constructor("tag:yaml.org,2002:int", _construct_int)
_Constructor.add_constructor("tag:yaml.org,2002:float", _construct_float)
_Constructor.add_constructor("tag:yaml.org,2002:map", _construct_map)
_Constructor.add_constructor("tag:yaml.org,2002:seq", _construct_seq)
for _tag in ("tag:yaml.org,2002:binary", "tag:yaml.org,2002:timestamp", "tag:yaml.org,2002:set",
             "tag:yaml.org,2002:omap", "tag:yaml.org,2002:pairs"):
    _Constructor.add_constructor(_tag, _construct_undefined)
_Constructor.add_constructor(None, _construct_undefined)


class _BoundedComposer(yaml.composer.Composer):
    """PyYAML's composer (not libyaml's, which recurses without a bound) with a depth bound."""

    def compose_node(self, parent, index):
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                mark = self.peek_event().start_mark
                raise YamlError(f"nested more than {MAX_DEPTH} levels deep", mark.line + 1, mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


class _PyLoader(_BoundedComposer, yaml.reader.Reader, yaml.scanner.Scanner, yaml.parser.Parser,
                _Constructor, _Resolver):
    """SafeLoader's parts with the core-schema resolver, a depth bound and an alias bound."""

    def __init__(self, stream):
        yaml.reader.Reader.__init__(self, stream)
        yaml.scanner.Scanner.__init__(self)
        yaml.parser.Parser.__init__(self)
        yaml.composer.Composer.__init__(self)
        _Constructor.__init__(self)
        _Resolver.__init__(self)
        self._depth = 0


try:
    from yaml.cyaml import CParser as _CParser
except ImportError:  # pragma: no cover - PyYAML without libyaml
    _CParser = None
if _CParser is not None:
    class _CLoader(_BoundedComposer, _CParser, _Constructor, _Resolver):
        """The same, with libyaml's scanner and parser for the events (about 10 times faster)."""

        def __init__(self, stream):
            _CParser.__init__(self, stream)
            yaml.composer.Composer.__init__(self)
            _Constructor.__init__(self)
            _Resolver.__init__(self)
            self._depth = 0

    _Loader = _CLoader
else:  # pragma: no cover - PyYAML without libyaml
    _Loader = _PyLoader


def _check_aliases(root: Any) -> None:
    """Refuses a node graph whose aliases would expand to more than MAX_ALIAS_NODES nodes.

    The composer shares the node of an anchor with each of its aliases, so the graph is small
    even when its expansion is not: count expanded sizes with memoisation, without expanding.
    """
    size: Dict[int, int] = {}
    seen_once: set = set()
    added = 0
    # Iterative post-order walk (no recursion on the input's depth).
    stack = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        if done:
            children = _children(node)
            size[key] = 1 + sum(size[id(c)] for c in children)
            continue
        if key in size:
            continue
        if key in seen_once:  # on the current path: a recursive alias
            raise YamlError("a recursive alias", node.start_mark.line + 1, node.start_mark)
        seen_once.add(key)
        stack.append((node, True))
        for c in _children(node):
            if id(c) not in size:
                stack.append((c, False))
    # Every reference to a node beyond its first is an alias: it adds that node's expansion.
    refs: Dict[int, int] = {}
    for node in _all_nodes(root).values():
        for c in _children(node):
            refs[id(c)] = refs.get(id(c), 0) + 1
    nodes = _all_nodes(root)
    for node_id, count in refs.items():
        if count > 1:
            added += (count - 1) * size[node_id]
            if added > MAX_ALIAS_NODES:
                mark = nodes[node_id].start_mark
                raise YamlError(f"aliases expand to more than {MAX_ALIAS_NODES} nodes "
                                "(an alias bomb?)", mark.line + 1, mark)


def _children(node: Any) -> List[Any]:
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    if isinstance(node, yaml.MappingNode):
        out = []
        for k, v in node.value:
            out.append(k)
            out.append(v)
        return out
    return []


def _all_nodes(root: Any) -> Dict[int, Any]:
    nodes: Dict[int, Any] = {}
    stack = [root]
    while stack:
        node = stack.pop()
        if id(node) in nodes:
            continue
        nodes[id(node)] = node
        stack.extend(_children(node))
    return nodes


def load_yaml(text: str) -> Any:
    """Parses one YAML document (text). Raises :class:`YamlError`."""
    if len(text) > MAX_DOCUMENT_BYTES:
        raise YamlError(f"the document is larger than {MAX_DOCUMENT_BYTES // (1 << 20)} MB")
    loader = _Loader(text)
    try:
        root = loader.get_single_node()
        if root is None:
            return None
        _check_aliases(root)
        return loader.construct_document(root)
    except YamlError:
        raise
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        problem = one_line(e.problem or e.context or "invalid YAML")
        if e.context and e.problem:
            problem = f"{problem} ({one_line(e.context)})"
        if mark is not None:
            raise YamlError(f"column {mark.column + 1}: YAML syntax error: {problem}",
                            mark.line + 1, mark) from None
        raise YamlError(f"YAML syntax error: {problem}") from None
    except yaml.YAMLError as e:
        raise YamlError(f"YAML error: {e}") from None
    except (ValueError, OverflowError) as e:  # a scalar its constructor cannot convert
        raise YamlError(f"invalid value: {e}") from None
    except RecursionError:  # pragma: no cover - bounded by MAX_DEPTH
        raise YamlError(f"nested more than {MAX_DEPTH} levels deep") from None
    finally:
        loader.dispose()


def load_yaml_file(path: "str | os.PathLike") -> Any:
    """Reads and parses a YAML file of at most 1 MB (UTF-8). Raises :class:`YamlError`."""
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_DOCUMENT_BYTES + 1)
    except OSError as e:
        raise YamlError(f"cannot read the file: {e.strerror or e}") from None
    if len(data) > MAX_DOCUMENT_BYTES:
        raise YamlError(f"the file is larger than {MAX_DOCUMENT_BYTES // (1 << 20)} MB")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise YamlError(f"not UTF-8 text (byte {e.start})") from None
    return load_yaml(text)


def first_duplicate(root: Any, path: str = "") -> "Optional[tuple]":
    """(key path, line) of the first key given twice in a mapping of ``root`` (as loaded by
    :func:`load_yaml`, which keeps the last value and remembers the duplicate), else None."""
    if isinstance(root, LineMap):
        for key in root.duplicates:
            return (f"{path}.{key}" if path else str(key)), root.key_lines.get(key)
        for k, v in root.items():
            found = first_duplicate(v, f"{path}.{k}" if path else str(k))
            if found:
                return found
    elif isinstance(root, list):
        for i, v in enumerate(root):
            found = first_duplicate(v, f"{path}[{i}]")
            if found:
                return found
    return None

