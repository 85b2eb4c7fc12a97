"""Reading a scenario's YAML text strictly: every problem is one line naming where it is.

`read_yaml` is ``yaml.safe_load`` with these differences, each refused with a ScenarioError
that names the line and column:

* control characters (anywhere, comments included) and files larger than `MAX_SCENARIO_BYTES`;
* documents nested deeper than `MAX_YAML_DEPTH`, or whose aliases expand past `MAX_YAML_NODES`;
* a key given twice in one mapping (YAML readers otherwise keep the last one without a word);
* YAML 1.1's surprises: ``010`` (octal 8) and ``1:30`` (base 60, 90) are refused, and
  ``1e6``-style numbers, which YAML 1.1 reads as strings, are read as numbers.
"""

from __future__ import annotations

import re
from typing import Any

import yaml

from tdsim.io.scenario_schema import MAX_SCENARIO_BYTES, MAX_YAML_DEPTH, MAX_YAML_NODES, ScenarioError

# every character YAML 1.1/1.2 allows in a stream (yaml.reader.Reader.NON_PRINTABLE's complement)
_NOT_PRINTABLE = re.compile("[^\x09\x0a\x0d\x20-\x7e\x85\xa0-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")
_EXPONENT_FLOAT = re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$")
_OCTAL = re.compile(r"^[-+]?0[0-9_]+$")


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader with a depth limit, refused duplicate keys and YAML 1.2's exponent numbers."""

    def __init__(self, text: str) -> None:
        super().__init__(text)
        self._depth = 0

    def compose_node(self, parent: yaml.Node | None, index: Any) -> yaml.Node:
        self._depth += 1
        try:
            if self._depth > MAX_YAML_DEPTH:
                mark = self.peek_event().start_mark
                raise ScenarioError(
                    f"{_where(mark)}: the document nests more than {MAX_YAML_DEPTH} levels deep "
                    "(a scenario needs four or five)"
                )
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: dict[Any, yaml.Node] = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                first = seen.get(key)
            except TypeError:  # an unhashable key: the base class says so
                break
            if first is not None:
                raise ScenarioError(
                    f"{_where(key_node.start_mark)}: duplicate key {key!r} (first at line "
                    f"{first.start_mark.line + 1}): a key may appear once in a mapping; remove one"
                )
            seen[key] = key_node
        return super().construct_mapping(node, deep=deep)

    def construct_yaml_int(self, node: yaml.ScalarNode) -> int:
        text = str(node.value)
        if ":" in text or (_OCTAL.match(text) and text.lstrip("+-") not in ("0",)):
            kind = "a base-60 number" if ":" in text else "an octal number"
            raise ScenarioError(
                f"{_where(node.start_mark)}: {text!r} is read by YAML 1.1 as {kind} "
                f"({super().construct_yaml_int(node)!r}); write the number you mean in decimal "
                "without leading zeros, or quote it"
            )
        return super().construct_yaml_int(node)

    def construct_yaml_float(self, node: yaml.ScalarNode) -> float:
        text = str(node.value)
        if ":" in text:
            raise ScenarioError(
                f"{_where(node.start_mark)}: {text!r} is read by YAML 1.1 as a base-60 number; write it in decimal"
            )
        return super().construct_yaml_float(node)


_StrictLoader.add_implicit_resolver("tag:yaml.org,2002:float", _EXPONENT_FLOAT, list("-+0123456789."))
_StrictLoader.add_constructor("tag:yaml.org,2002:int", _StrictLoader.construct_yaml_int)
_StrictLoader.add_constructor("tag:yaml.org,2002:float", _StrictLoader.construct_yaml_float)


def _where(mark: Any) -> str:
    return f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else "somewhere"


def _expanded_size(root: yaml.Node) -> int:
    """Nodes the document has once every alias is replaced by a copy of its anchor (iterative:
    the depth is already bounded, but a wide document should not cost recursion either)."""
    memo: dict[int, int] = {}
    active: set[int] = set()
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, children_done = stack.pop()
        key = id(node)
        if key in memo:
            continue
        if isinstance(node, yaml.SequenceNode):
            children = list(node.value)
        elif isinstance(node, yaml.MappingNode):
            children = [x for pair in node.value for x in pair]
        else:
            children = []
        if not children_done:
            if key in active:
                raise ScenarioError("an alias refers to a node that contains it (a recursive document)")
            active.add(key)
            stack.append((node, True))
            stack.extend((c, False) for c in children if id(c) not in memo)
            continue
        size = 1 + sum(memo.get(id(c), 0) for c in children)
        active.discard(key)
        memo[key] = size
        if size > MAX_YAML_NODES:
            raise ScenarioError(f"the document expands to more than {MAX_YAML_NODES} YAML nodes (aliases of aliases?)")
    return memo[id(root)]


def read_yaml(text: str, source: str = "<string>") -> Any:
    """The YAML document in ``text`` (module docstring); ScenarioError naming the line otherwise."""
    if len(text) > MAX_SCENARIO_BYTES:
        raise ScenarioError(f"{source}: {len(text)} characters, more than a scenario may have ({MAX_SCENARIO_BYTES})")
    bad = _NOT_PRINTABLE.search(text)
    if bad is not None:
        line = text.count("\n", 0, bad.start()) + 1
        column = bad.start() - (text.rfind("\n", 0, bad.start()) + 1) + 1
        n = len(_NOT_PRINTABLE.findall(text))
        more = f" ({n} such characters in the file)" if n > 1 else ""
        raise ScenarioError(
            f"{source}: line {line}, column {column}: control character U+{ord(bad.group()):04X} is not allowed "
            f"in YAML, not even in a comment{more}; remove it"
        )
    loader = _StrictLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        try:
            _expanded_size(node)
        except ScenarioError as exc:
            raise ScenarioError(f"{source}: refused: {exc}") from None
        return loader.construct_document(node)
    except ScenarioError as exc:
        raise ScenarioError(f"{source}: {exc}" if not str(exc).startswith(source) else str(exc)) from None
    except yaml.MarkedYAMLError as exc:
        what = exc.problem or exc.context or "cannot be read"
        raise ScenarioError(f"{source}: {_where(exc.problem_mark)}: not valid YAML: {what}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{source}: not valid YAML: {' '.join(str(exc).split())}") from None
    except RecursionError:
        raise ScenarioError(f"{source}: refused: the document nests too deeply") from None
    finally:
        loader.dispose()
