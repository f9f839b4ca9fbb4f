"""Write src/myofiber/lu_generated.py: the straight-line sparse LU and solves
of the excitation Jacobian's static plan (numerics.straight_line_source).
The plan is that of the `paper` set; every set whose Jacobian has the same
pattern (paper, reference and their scalings) uses it, any other falls back
to the plan's loops (excitation.make_workspace compares the plan's hash).

    python workflow/scripts/make_lu.py          # rewrite
    python workflow/scripts/make_lu.py --check  # exit 1 if out of date (tests)
"""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "src" / "myofiber" / "lu_generated.py"
COMMAND = "python workflow/scripts/make_lu.py"


def render() -> str:
    from myofiber import excitation as ex
    from myofiber import numerics as nu
    from myofiber.params import resolve

    ip, dia = ex.sparse_plan(resolve("paper").to_record())
    return nu.straight_line_source(ip, dia, COMMAND)


def main(argv) -> int:
    text = render()
    if "--check" in argv:
        if not OUT.exists() or OUT.read_text() != text:
            print(f"{OUT.relative_to(ROOT)} is out of date: run {COMMAND}", file=sys.stderr)
            return 1
        return 0
    OUT.write_text(text)
    print(f"wrote {OUT.relative_to(ROOT)} ({text.count(chr(10))} lines)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
