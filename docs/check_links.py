"""Check the local links of the built site: every ``href`` and ``src`` that points into the site
(not ``http(s):``, ``mailto:`` or a bare ``#anchor`` on the same page) must name a file that exists,
and its ``#anchor``, if any, an ``id`` in that file.

    python docs/check_links.py docs/_build/html

Sphinx's own ``linkcheck`` builder needs the network; this needs only the built files. Exit 1 and a
list of the broken links if any is broken.
"""

from __future__ import annotations

import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

#: Folders of the site that hold no pages: the theme's templates in ``_static`` (Jinja macros, not HTML).
SKIP = ("_static", "_sources", "_images", "_downloads")


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.links: list[str] = []
        self.ids: set[str] = set()

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        for name, value in attrs:
            if value is None:
                continue
            if name in ("href", "src") and not (tag == "link" and name == "href" and value.startswith("data:")):
                self.links.append(value)
            if name in ("id", "name"):
                self.ids.add(value)


def _parse(path: Path) -> _Links:
    parser = _Links()
    parser.feed(path.read_text(encoding="utf-8", errors="replace"))
    return parser


def check(site: Path) -> list[str]:
    """The broken local links of the site, as ``page: link (reason)``."""
    pages = {p: _parse(p) for p in site.rglob("*.html") if p.relative_to(site).parts[0] not in SKIP}
    broken = []
    for page, parsed in pages.items():
        for link in parsed.links:
            parts = urlsplit(link)
            if parts.scheme or parts.netloc or link.startswith(("mailto:", "javascript:", "data:")):
                continue
            if not parts.path:  # an anchor on this page
                if parts.fragment and unquote(parts.fragment) not in parsed.ids:
                    broken.append(f"{page.relative_to(site)}: {link} (no such anchor)")
                continue
            target = (page.parent / unquote(parts.path)).resolve()
            if target.is_dir():
                target = target / "index.html"
            if not target.exists():
                broken.append(f"{page.relative_to(site)}: {link} (no such file)")
            elif parts.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else _parse(target).ids
                if unquote(parts.fragment) not in ids:
                    broken.append(f"{page.relative_to(site)}: {link} (no such anchor)")
    return broken


def main(argv: list[str]) -> int:
    site = Path(argv[1] if len(argv) > 1 else "docs/_build/html").resolve()
    if not (site / "index.html").exists():
        print(f"{site}: no built site here (index.html missing)", file=sys.stderr)
        return 2
    broken = check(site)
    for line in broken:
        print(line)
    pages = sum(1 for p in site.rglob("*.html") if p.relative_to(site).parts[0] not in SKIP)
    print(f"{len(broken)} broken local link(s) in {pages} pages", file=sys.stderr)
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
