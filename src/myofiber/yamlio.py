"""A strict YAML loader: safe, and a duplicate key is an error instead of the
last one silently winning (docs/reliability.md).  Used for the parameter
files and meant for the workflow's config files too."""

from __future__ import annotations

from pathlib import Path

import yaml

__all__ = ["YAMLInputError", "StrictLoader", "load_strict", "loads_strict", "read_regular", "MAX_NODES", "schema"]


class YAMLInputError(ValueError):
    """A YAML file that cannot be read, parsed, or has a duplicate key; the
    message names the file (and the line, where known)."""


# the nodes a document may hold with every alias expanded: anchors and
# aliases let a few lines stand for 10^9 items (a "billion laughs"), which
# the construction and every later walk over the data would then visit
MAX_NODES = 100_000


def _expanded_size(node, memo: dict, budget: int) -> int:
    """Nodes of `node`'s tree with every alias expanded, counted up to just
    past `budget` (an alias is the same node object, so `memo` keeps this
    linear in the distinct nodes)."""
    key = id(node)
    if key in memo:
        return memo[key]
    n = 1
    if isinstance(node, yaml.SequenceNode):
        children = node.value
    elif isinstance(node, yaml.MappingNode):
        children = [x for pair in node.value for x in pair]
    else:
        children = ()
    for child in children:
        n += _expanded_size(child, memo, budget)
        if n > budget:
            break
    memo[key] = n
    return n


# libyaml's parser where PyYAML was built with it (the wheels are): the same
# nodes and marks as the pure-Python parser, parsed some ten times faster,
# which a job's start-up pays for its parameter and protocol files
_SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class StrictLoader(_SafeLoader):
    """SafeLoader that refuses duplicate mapping keys and documents whose
    aliases expand beyond MAX_NODES nodes."""

    max_nodes = MAX_NODES

    def get_single_data(self):
        node = self.get_single_node()
        if node is None:
            return None
        if _expanded_size(node, {}, self.max_nodes) > self.max_nodes:
            raise yaml.constructor.ConstructorError(
                None, None, f"the document's aliases expand it beyond {self.max_nodes} nodes", node.start_mark)
        return self.construct_document(node)


def _construct_mapping(loader: StrictLoader, node: yaml.MappingNode, deep: bool = False):
    loader.flatten_mapping(node)  # resolves `<<` merge keys first
    seen: dict = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        try:
            hash(key)
        except TypeError:
            raise yaml.constructor.ConstructorError(
                "while constructing a mapping", node.start_mark,
                "found an unhashable key", key_node.start_mark) from None
        if key in seen:
            raise yaml.constructor.ConstructorError(
                "while constructing a mapping", node.start_mark,
                f"found duplicate key {key!r} (first on line {seen[key] + 1})", key_node.start_mark)
        seen[key] = key_node.start_mark.line
    return _SafeLoader.construct_mapping(loader, node, deep=deep)


StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def _one_line(exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc)
    where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
    return f"{where}{problem}"


def loads_strict(text: str, origin: str = "<string>"):
    """Parse YAML text strictly; errors name `origin`."""
    try:
        return yaml.load(text, Loader=StrictLoader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.YAMLError as exc:
        raise YAMLInputError(f"malformed YAML in {origin}: {_one_line(exc)}") from None


# a larger file is not a hand-written configuration or protocol
MAX_BYTES = 1 << 20


def read_regular(path: str | Path, max_bytes: int = MAX_BYTES) -> str:
    """The text of a regular file of at most `max_bytes`: anything else (a
    FIFO or device, which would block or never end; a directory) is refused
    before it is opened.  OSError / ValueError naming the file."""
    import stat

    path = Path(path)
    st = path.stat()
    if not stat.S_ISREG(st.st_mode):
        raise ValueError(f"{path}: not a regular file")
    if st.st_size > max_bytes:
        raise ValueError(f"{path}: {st.st_size} bytes, above the {max_bytes} bytes a YAML input may have")
    return path.read_text()


def load_strict(path: str | Path):
    """Read and parse one YAML file strictly; errors name the file."""
    path = Path(path)
    try:
        text = read_regular(path)
    except FileNotFoundError:
        raise YAMLInputError(f"YAML file not found: {path}") from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise YAMLInputError(f"cannot read YAML file {path}: {exc}") from None
    return loads_strict(text, str(path))


def schema(name: str) -> dict:
    """The package's schema `name` (`schemas/NAME`, YAML or JSON): the one
    loader of every schema.  A fresh copy each call, which the caller may
    complete (enums that derive from a registry are filled in at load)."""
    import json
    from importlib import resources

    text = resources.files("myofiber").joinpath("schemas", name).read_text()
    return json.loads(text) if name.endswith(".json") else loads_strict(text, f"schemas/{name}")
