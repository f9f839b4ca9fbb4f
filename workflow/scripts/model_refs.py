"""References to the model specification: the old form "MODEL.md §n" (the
specification kept outside the repository) -> the page of docs/model/ that
describes section n.

    python workflow/scripts/model_refs.py --check [PATH ...]  # list stray references, exit 1 if any
    python workflow/scripts/model_refs.py --fix [PATH ...]    # rewrite them in place

PATHs default to src, docs, README.md, tests, workflow and config.  In
Markdown files a reference becomes a link relative to the file (plain text
inside inline code); elsewhere it becomes the plain path
`docs/model/PAGE.md#anchor`.  Ranges and lists ("§1-4", "§5, §11") become
the pages they cover.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MODEL_DOCS = ROOT / "docs" / "model"
DEFAULT_PATHS = ("src", "docs", "README.md", "tests", "workflow", "config")
SUFFIXES = {".py", ".md", ".rst", ".yaml", ".yml", ".json", ".smk", ".txt", ".cfg", ".toml"}
# files that name the old form on purpose: this script, its test, the
# parameter-table generator, and paper.yaml, whose `source:` fields the generator turns into
# links (left as they are so that the base file needs no edit)
SKIP = {ROOT / "workflow" / "scripts" / "model_refs.py", ROOT / "workflow" / "scripts" / "param_table.py",
        ROOT / "config" / "params" / "paper.yaml", ROOT / "tests" / "test_model_docs.py"}

# section of the specification -> (page of docs/model/, anchor on it or "")
SECTIONS: dict[int, tuple[str, str]] = {
    1: ("excitation.md", "membrane-potential"),
    2: ("excitation.md", "dhpr-ryr-coupling"),
    3: ("excitation.md", "calcium-magnesium-and-buffers"),
    4: ("excitation.md", "regulatory-units"),
    5: ("mechanics.md", ""),
    6: ("myosin-cycle.md", ""),
    7: ("engine.md", ""),
    8: ("protocols.md", ""),
    9: ("observables.md", ""),
    10: ("excitation.md", "initial-state"),
    11: ("reference-set.md", ""),
    12: ("targets.md", ""),
}
INDEX = ("index.md", "")
# Markdown generated from a file with plain references: plain there too
PLAIN = {ROOT / "config" / "README.md"}

_SEC = r"(?:§|\\u00a7|\\\\u00a7)"
_ITEM = r"[0-9]+(?:\s*[-–]\s*[0-9]+)?"
PATTERN = re.compile(
    r"MODEL\.md(?P<spec>\s*(?:" + _SEC + r"\s*" + _ITEM + r"(?:\s*,\s*" + _SEC + r"\s*" + _ITEM + r")*"
    r"|sections?\s+" + _ITEM + r"))?")


def sections(spec: str | None) -> list[int]:
    """The section numbers a reference names, in order ("§1-4, §10" -> 1..4, 10)."""
    out: list[int] = []
    for a, b in re.findall(r"([0-9]+)(?:\s*[-–]\s*([0-9]+))?", re.sub(_SEC, " ", spec or "")):
        out += list(range(int(a), int(b or a) + 1))
    return out


def targets(spec: str | None) -> list[tuple[str, str]]:
    """(page, anchor) for a reference: one target per page; the anchor only
    when a page is named for a single section."""
    secs = sections(spec)
    if not secs:
        return [INDEX]
    pages: dict[str, list[str]] = {}
    for s in secs:
        if s not in SECTIONS:
            raise ValueError(f"no page for section {s}")
        page, anchor = SECTIONS[s]
        pages.setdefault(page, []).append(anchor)
    return [(p, a[0] if len(a) == 1 else "") for p, a in pages.items()]


def replacement(spec: str | None, file: Path | None = None, in_code: bool = False) -> str:
    out = []
    for page, anchor in targets(spec):
        text = f"docs/model/{page}" + (f"#{anchor}" if anchor else "")
        if file is not None and file.suffix == ".md" and not in_code and file.resolve() not in PLAIN:
            rel = os.path.relpath(MODEL_DOCS / page, file.resolve().parent)
            out.append(f"[{text}]({rel}" + (f"#{anchor}" if anchor else "") + ")")
        else:
            out.append(text)
    return ", ".join(out)


def _files(paths):
    seen = set()
    for p in paths:
        p = Path(p)
        found = [p] if p.is_file() else sorted(p.rglob("*")) if p.is_dir() else []
        for f in found:
            real = f.resolve()
            # once per real file (src/myofiber/data/params links to config/params)
            if (f.is_file() and f.suffix in SUFFIXES and "__pycache__" not in f.parts
                    and real not in SKIP and real not in seen):
                seen.add(real)
                yield f


def _in_code(line: str, pos: int) -> bool:
    return line[:pos].count("`") % 2 == 1


def convert(text: str, file: Path | None = None) -> str:
    lines = text.split("\n")
    fenced = False
    for i, line in enumerate(lines):
        if line.lstrip().startswith("```"):
            fenced = not fenced
        lines[i] = PATTERN.sub(
            lambda m: replacement(m.group("spec"), file, fenced or _in_code(line, m.start())), line)
    return "\n".join(lines)


def stray(paths=DEFAULT_PATHS) -> list[str]:
    """'file:line: text' of every remaining reference to MODEL.md."""
    out = []
    for f in _files(paths):
        try:
            text = f.read_text()
        except UnicodeDecodeError:
            continue
        for n, line in enumerate(text.splitlines(), 1):
            if "MODEL.md" in line:
                out.append(f"{f}:{n}: {line.strip()}")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--check", action="store_true", help="list stray references; exit 1 if any")
    g.add_argument("--fix", action="store_true", help="rewrite them in place")
    ap.add_argument("paths", nargs="*", default=list(DEFAULT_PATHS))
    args = ap.parse_args(argv)
    os.chdir(ROOT)
    if args.fix:
        for f in _files(args.paths):
            try:
                text = f.read_text()
            except UnicodeDecodeError:
                continue
            new = convert(text, f)
            if new != text:
                f.write_text(new)
                print(f"rewrote {f}")
    left = stray(args.paths)
    for line in left:
        print(line)
    return 1 if left else 0


if __name__ == "__main__":
    sys.exit(main())
