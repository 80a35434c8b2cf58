"""Checks the built documentation: every public name has its page, every
notebook page its figures.  ``python docs/check_site.py [docs/_build/html]``."""
from __future__ import annotations

import re
import sys
from pathlib import Path

import wheelset as ws


#: A script, style sheet, font or frame that a page would fetch from another host
#: (http:, https: or protocol-relative //); links a reader follows are not loads.
_LOAD = re.compile(r"""<(?:script|link|img|iframe|source)\b[^>]*?\b(?:src|href)\s*=\s*["']"""
                   r"""((?:https?:)?//[^"']+)""", re.I)
_CSS_LOAD = re.compile(r"""(?:@import\s+(?:url\()?|url\()\s*["']?((?:https?:)?//[^"')\s]+)""",
                       re.I)


def network_loads(html: Path) -> list:
    """Every reference in the built site that a browser would fetch from the
    network to show a page (scripts, styles, fonts, images), as 'file: url'."""
    found = []
    for page in sorted(html.rglob("*.html")):
        text = page.read_text(errors="replace")
        for tag in re.findall(r"<(?:script|link|img|iframe|source)\b[^>]*>", text, re.I):
            if tag.lower().startswith("<link") and not re.search(
                    r"rel\s*=\s*[\"']?[^\"'>]*(stylesheet|preload|icon|modulepreload)", tag, re.I):
                continue   # <link rel="canonical"> and the like are not loaded
            m = _LOAD.search(tag)
            if m:
                found.append(f"{page.relative_to(html)}: {m.group(1)}")
    for css in sorted(html.rglob("*.css")):
        for m in _CSS_LOAD.finditer(css.read_text(errors="replace")):
            found.append(f"{css.relative_to(html)}: {m.group(1)}")
    return found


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
    remote = network_loads(html)
    for r in remote:
        print(f"loads from the network: {r}")
    if not (html / "_static" / "mathjax" / "tex-chtml.js").exists():
        missing.append("_static/mathjax/tex-chtml.js (the local MathJax)")
    for m in missing:
        print(f"missing: {m}")
    for t in thin:
        print(f"no figures: {t}")
    print(f"{len(names)} public names, {len(list((root / 'notebooks').glob('*.ipynb')))} "
          f"notebooks checked, {len(list(html.rglob('*.html')))} pages read for network "
          f"loads: {'ok' if not (missing or thin or remote) else 'FAILED'}")
    return 1 if missing or thin or remote else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
