"""A strict YAML loader: safe, and a duplicate key is an error instead of the
last one silently winning (docs/reliability.md).  Used for the parameter
files and meant for the workflow's config files too."""

from __future__ import annotations

from pathlib import Path

import yaml

__all__ = ["YAMLInputError", "StrictLoader", "load_strict", "loads_strict", "schema"]


class YAMLInputError(ValueError):
    """A YAML file that cannot be read, parsed, or has a duplicate key; the
    message names the file (and the line, where known)."""


class StrictLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate mapping keys."""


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
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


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


def load_strict(path: str | Path):
    """Read and parse one YAML file strictly; errors name the file."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise YAMLInputError(f"YAML file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as exc:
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
