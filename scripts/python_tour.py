#!/usr/bin/env python3
"""Runs the tour of docs/python.md: its ```python blocks under "A five-minute tour", in order,
as one program, in a scratch folder that sees the repository's maps/ and docs/.

    PYTHONPATH=build/python python3 scripts/python_tour.py [OUT_DIR]

OUT_DIR (e.g. docs/img) receives the picture the tour draws (python-k-of-t.png). Exit 1 if
a block fails (tests/python/test_docs.py runs it).
"""

import os
import re
import shutil
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def tour_blocks(doc: Path) -> list:
    text = doc.read_text(encoding="utf-8")
    start = text.index("## A five-minute tour")
    end = text.find("\n## ", start + 1)
    section = text[start:end if end >= 0 else len(text)]
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


def main(argv) -> int:
    out = Path(argv[1]).resolve() if len(argv) > 1 else None
    blocks = tour_blocks(ROOT / "docs/python.md")
    if not blocks:
        print("python_tour: no python blocks in the tour of docs/python.md", file=sys.stderr)
        return 1
    with tempfile.TemporaryDirectory(prefix="vmcs-tour-") as d:
        for name in ("maps", "docs"):
            os.symlink(ROOT / name, Path(d) / name)
        cwd = os.getcwd()
        os.chdir(d)
        try:
            scope: dict = {"__name__": "__tour__"}
            for k, code in enumerate(blocks, 1):
                print(f"--- tour block {k}/{len(blocks)}", flush=True)
                exec(compile(code, f"docs/python.md tour block {k}", "exec"), scope)  # noqa: S102
        finally:
            os.chdir(cwd)
        if out is not None:
            out.mkdir(parents=True, exist_ok=True)
            shutil.copy(Path(d) / "python-k-of-t.png", out / "python-k-of-t.png")
            print(f"python_tour: wrote {out / 'python-k-of-t.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
