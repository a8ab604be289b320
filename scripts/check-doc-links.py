#!/usr/bin/env python3
"""Checks that every internal link of the documentation resolves: a relative link names a
file that exists, and a `#anchor` names a heading of its page (mdBook's and GitHub's ids:
the heading's text, lower case, spaces as `-`, other punctuation dropped). External links
(http, https, mailto) are not followed: CI has no network.

Usage: scripts/check-doc-links.py [FILE.md ...]  (default: README.md, CHANGELOG.md, the
crate READMEs and every page of docs/). Exit 1, one line per broken link, if any is.
"""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
LINK = re.compile(r"(?<!!)\[(?:[^\]\[]|\[[^\]]*\])*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)|!\[[^\]]*\]\(([^)\s]+)\)")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")


def prose(text):
    """The lines outside fenced code blocks, with inline code removed (links in code are
    not links), as (line number, line) pairs."""
    fenced = comment = False
    for number, line in enumerate(text.splitlines(), 1):
        if not comment and line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        if fenced:
            continue
        # HTML comments (a page's placeholders) are not links either.
        if comment:
            if "-->" not in line:
                continue
            line, comment = line.split("-->", 1)[1], False
        line = re.sub(r"<!--.*?-->", "", line)
        if "<!--" in line:
            line, comment = line.split("<!--", 1)[0], True
        yield number, re.sub(r"`[^`]*`", "``", line)


def anchor_of(heading):
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # a link's text only
    text = re.sub(r"<[^>]+>", "", text).replace("`", "")
    return "".join(c for c in text.lower().replace(" ", "-") if c.isalnum() or c in "-_")


def anchors(path):
    found, seen = set(), {}
    fenced = False
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        match = None if fenced else HEADING.match(line)
        if match:
            base = anchor_of(match.group(2))
            n = seen.get(base, 0)
            seen[base] = n + 1
            found.add(base if n == 0 else f"{base}-{n}")
    return found


def default_files():
    files = [ROOT / "README.md", ROOT / "CHANGELOG.md"]
    files += sorted(ROOT.glob("*/README.md"))
    files += sorted((ROOT / "docs").rglob("*.md"))
    return [f for f in files if f.exists()]


def main(argv):
    files = [pathlib.Path(a).resolve() for a in argv] or default_files()
    broken = 0
    for doc in files:
        text = doc.read_text(encoding="utf-8")
        for number, line in prose(text):
            for match in LINK.finditer(line):
                target = match.group(1) or match.group(2)
                if re.match(r"^[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
                    continue
                path_part, _, anchor = target.partition("#")
                dest = (doc.parent / path_part).resolve() if path_part else doc
                where = f"{doc.relative_to(ROOT)}:{number}: ({target})"
                if DOCS in doc.parents and DOCS not in dest.parents:
                    # The book holds docs/ only: a link out of it is broken in the HTML.
                    print(f"{where}: leaves docs/ (the book): link the repository's URL")
                    broken += 1
                elif not dest.exists():
                    print(f"{where}: no file {dest.relative_to(ROOT) if dest.is_relative_to(ROOT) else dest}")
                    broken += 1
                elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
                    print(f"{where}: no heading #{anchor} in {dest.relative_to(ROOT)}")
                    broken += 1
    print(f"doc links: {len(files)} files checked, {broken} broken", file=sys.stderr)
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
