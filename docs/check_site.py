"""Checks the built documentation: every public name has its page, every
notebook page its figures.  ``python docs/check_site.py [docs/_build/html]``."""
from __future__ import annotations

import re
import sys
from pathlib import Path

import wheelset as ws


def main(site: str = "docs/_build/html") -> int:
    html = Path(site)
    root = Path(__file__).resolve().parent.parent
    names = [f"wheelset.{n}" for n in ws.__all__ if n not in ("examples", "study")]
    names += [f"wheelset.study.{n}" for n in ws.study.__all__]
    missing = [n for n in names if not (html / "generated" / f"{n}.html").exists()]
    examples = (html / "api.html").read_text()
    if 'id="module-wheelset.examples"' not in examples:
        missing.append("wheelset.examples")
    thin = []
    for nb in sorted((root / "notebooks").glob("*.ipynb")):
        page = html / "notebooks" / f"{nb.stem}.html"
        if not page.exists():
            missing.append(str(page))
            continue
        figures = len(re.findall(r"<img [^>]*src=\"[^\"]+\.png\"", page.read_text()))
        if figures < 2:
            thin.append(f"{nb.name}: {figures} figures")
    for m in missing:
        print(f"missing: {m}")
    for t in thin:
        print(f"no figures: {t}")
    print(f"{len(names)} public names, {len(list((root / 'notebooks').glob('*.ipynb')))} "
          f"notebooks checked: {'ok' if not (missing or thin) else 'FAILED'}")
    return 1 if missing or thin else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
