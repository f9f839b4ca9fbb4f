"""Write config/README.md: a table of every config key, from the
`description:` entries of workflow/schemas/config.schema.yaml and the values
of config/config.yaml (and config/quick.yaml where it differs).

    python workflow/scripts/config_readme.py          # rewrite
    python workflow/scripts/config_readme.py --check  # exit 1 if out of date (tests)
"""

import json
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
README = ROOT / "config" / "README.md"
MISSING = object()


def _deref(node, schema):
    while "$ref" in node:
        ref = node["$ref"].split("/")[-1]
        node = {**schema["$defs"][ref], **{k: v for k, v in node.items() if k != "$ref"}}
    return node


def _kind(node):
    if "enum" in node:
        return " \\| ".join(map(str, node["enum"]))
    t = node.get("type", "")
    if t == "array":
        return "list"
    if t == "object":
        return "mapping"
    return t


def _get(cfg, path):
    for key in path:
        if not isinstance(cfg, dict) or key not in cfg:
            return MISSING
        cfg = cfg[key]
    return cfg


def _show(value):
    if value is MISSING:
        return ""
    text = json.dumps(value, ensure_ascii=False)
    return f"`{text}`" if len(text) <= 60 else f"`{text[:57]}...`"


def rows(schema, cfg, quick, node=None, path=()):
    node = _deref(schema if node is None else node, schema)
    out = []
    if path:
        q = _get(quick, path)
        d = _get(cfg, path)
        leaf = node.get("type") != "object" or "additionalProperties" in node and "properties" not in node
        out.append((".".join(path), _kind(node), node.get("description", ""),
                    _show(d) if leaf else "", _show(q) if leaf and q is not MISSING and q != d else ""))
    for key, sub in node.get("properties", {}).items():
        out += rows(schema, cfg, quick, sub, path + (key,))
    return out


def render() -> str:
    schema = yaml.safe_load(SCHEMA.read_text())
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    quick = yaml.safe_load((ROOT / "config" / "quick.yaml").read_text())
    lines = [
        "# Configuration keys",
        "",
        "Generated from `workflow/schemas/config.schema.yaml` by `workflow/scripts/config_readme.py`;",
        "do not edit. `config/config.yaml` holds the defaults of `snakemake --cores 2`;",
        "`config/quick.yaml` is merged over it by `profiles/quick`. Every config is validated against",
        "the schema before the DAG is built, and a duplicate key in a config file is an error.",
        "",
        "| key | type | description | default | quick |",
        "|---|---|---|---|---|",
    ]
    for key, kind, desc, default, q in rows(schema, cfg, quick):
        desc = " ".join(desc.split()).replace("|", "\\|")
        lines.append(f"| `{key}` | {kind} | {desc} | {default} | {q} |")
    return "\n".join(lines) + "\n"


def main(argv) -> int:
    text = render()
    if "--check" in argv:
        if not README.exists() or README.read_text() != text:
            print(f"{README.relative_to(ROOT)} is out of date: run python workflow/scripts/config_readme.py",
                  file=sys.stderr)
            return 1
        return 0
    README.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
