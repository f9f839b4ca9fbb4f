"""Write workflow/envs/myofiber.yaml from environment.txt, so that the conda
environment of every rule (`--sdm conda`, e.g. on a cluster) installs exactly
the pinned packages and the project, as the README's pip command does.

    python workflow/scripts/make_env.py          # rewrite
    python workflow/scripts/make_env.py --check  # exit 1 if out of date (tests)
"""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ENV = ROOT / "workflow" / "envs" / "myofiber.yaml"


def render() -> str:
    pins = []
    for line in (ROOT / "environment.txt").read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line and not line.startswith("-e"):
            pins.append(line)
    lines = [
        "# Generated from environment.txt by workflow/scripts/make_env.py; do not edit.",
        "# conda runs pip in this file's directory, so ../.. is the project.",
        "channels:",
        "  - conda-forge",
        "dependencies:",
        "  - python=3.11",
        "  - pip",
        "  - pip:",
    ]
    lines += [f"      - {p}" for p in pins]
    lines.append("      - -e ../..")
    return "\n".join(lines) + "\n"


def main(argv) -> int:
    text = render()
    if "--check" in argv:
        if not ENV.exists() or ENV.read_text() != text:
            print(f"{ENV.relative_to(ROOT)} is out of date: run python workflow/scripts/make_env.py", file=sys.stderr)
            return 1
        return 0
    ENV.parent.mkdir(parents=True, exist_ok=True)
    ENV.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
