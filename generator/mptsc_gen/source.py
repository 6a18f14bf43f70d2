"""YAML loading that remembers where every value came from.

PyYAML's composer gives nodes with marks; we build plain Python values from them and a
table from field path to (line, column), so later stages can point at the exact line.
Duplicate keys, which PyYAML would silently overwrite, are reported here.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Tuple

import yaml

from .errors import Problem, SpecError

Path = Tuple[Any, ...]


def path_str(path: Path) -> str:
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


@dataclass
class Located:
    """Parsed document plus where each value and each mapping key sits in the file."""

    file: str
    data: Any
    values: Dict[Path, Tuple[int, int]] = field(default_factory=dict)
    keys: Dict[Path, Tuple[int, int]] = field(default_factory=dict)

    def where(self, path: Path, key: bool = False) -> Tuple[Optional[int], Optional[int]]:
        """Line and column of the value at `path` (or of its key); falls back to the
        nearest enclosing value that has a location."""
        table = self.keys if key else self.values
        if path in table:
            return table[path]
        p = tuple(path)
        while p:
            p = p[:-1]
            if p in self.values:
                return self.values[p]
        return (None, None)

    def problem(self, path: Path, message: str, key: bool = False) -> Problem:
        line, col = self.where(path, key)
        return Problem(self.file, line, col, path_str(path), message)


class _Builder:
    def __init__(self, file: str):
        self.file = file
        self.ctor = yaml.constructor.SafeConstructor()
        self.values: Dict[Path, Tuple[int, int]] = {}
        self.keys: Dict[Path, Tuple[int, int]] = {}
        self.problems: List[Problem] = []

    @staticmethod
    def _mark(node) -> Tuple[int, int]:
        return (node.start_mark.line + 1, node.start_mark.column + 1)

    def build(self, node, path: Path):
        self.values[path] = self._mark(node)
        if isinstance(node, yaml.MappingNode):
            out: Dict[str, Any] = {}
            for knode, vnode in node.value:
                if not isinstance(knode, yaml.ScalarNode):
                    line, col = self._mark(knode)
                    self.problems.append(Problem(self.file, line, col, path_str(path),
                                                 "found a complex mapping key; allowed: plain names"))
                    continue
                if knode.tag == "tag:yaml.org,2002:merge":
                    line, col = self._mark(knode)
                    self.problems.append(Problem(self.file, line, col, path_str(path),
                                                 "found a YAML merge key '<<'; allowed: explicit keys"))
                    continue
                key = str(knode.value)
                kpath = path + (key,)
                if key in out:
                    line, col = self._mark(knode)
                    first = self.keys[kpath][0]
                    self.problems.append(Problem(
                        self.file, line, col, path_str(kpath),
                        f"found a duplicate name '{key}' (first defined on line {first}); "
                        "allowed: each name once"))
                    continue
                self.keys[kpath] = self._mark(knode)
                out[key] = self.build(vnode, kpath)
                if isinstance(vnode, (yaml.MappingNode, yaml.SequenceNode)) and not vnode.flow_style:
                    # a block collection starts on the line after its key; point at the key
                    self.values[kpath] = self.keys[kpath]
            return out
        if isinstance(node, yaml.SequenceNode):
            return [self.build(v, path + (i,)) for i, v in enumerate(node.value)]
        return self.ctor.construct_object(node, deep=True)


def load_yaml(text: str, file: str) -> Located:
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        # The context mark is where the broken construct began (an unclosed '{', say);
        # the problem mark is where the parser noticed. Point at the cause, name both.
        mark = exc.context_mark or exc.problem_mark
        line = mark.line + 1 if mark else None
        col = mark.column + 1 if mark else None
        what = exc.problem or "invalid YAML"
        if exc.context and exc.problem_mark is not None:
            what = f"{exc.context}: {what} on line {exc.problem_mark.line + 1}"
        raise SpecError([Problem(file, line, col, "", f"YAML syntax: {what}; allowed: a YAML mapping "
                                                       "as in the plant schema")]) from None
    except yaml.YAMLError as exc:
        raise SpecError([Problem(file, None, None, "", f"YAML syntax: {exc}")]) from None
    if root is None:
        raise SpecError([Problem(file, 1, 1, "", "found an empty file; allowed: a plant mapping "
                                                 "(name, states, inputs, dynamics, ...)")])
    b = _Builder(file)
    data = b.build(root, ())
    if b.problems:
        raise SpecError(b.problems)
    return Located(file, data, b.values, b.keys)
