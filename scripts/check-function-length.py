#!/usr/bin/env python3
"""Fails when a Rust function under the given folders is longer than the house limit.

STYLE.md: "A function reads on one screen (about 80 lines at most); a long command is a
pipeline of named stages that hand values on." A function's length is counted from the
line of its `fn` to the line of its closing brace, both included (doc comments and
attributes above it do not count). Strings, characters and comments are skipped when
the braces are matched, so a `{` inside a format string does not end a body.

usage: scripts/check-function-length.py [--max N] PATH...   (default: the commands folder)
       scripts/check-function-length.py --self-test   (shows that it fails on a long function)
"""

import re
import sys
from pathlib import Path

LIMIT = 80

# Functions allowed over the limit, as "path::function" (the path as given on the command
# line): none. Add one only with the reason beside it, and only while it is being split.
ALLOWED: set = set()

FN = re.compile(r"^\s*(?:pub(?:\([^)]*\))?\s+)?(?:const\s+|async\s+|unsafe\s+|extern\s+\"[^\"]*\"\s+)*fn\s+(\w+)")


def code_only(text):
    """`text` with comments, strings and character literals blanked (newlines kept)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        nxt = text[i + 1] if i + 1 < n else ""
        if c == "/" and nxt == "/":
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif c == "/" and nxt == "*":
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "r" and re.match(r'r#*"', text[i:]) and not (i and (text[i - 1].isalnum() or text[i - 1] == "_")):
            hashes = len(re.match(r"r(#*)\"", text[i:]).group(1))
            end = text.find('"' + "#" * hashes, i + 2 + hashes)
            j = n if end < 0 else end + 1 + hashes
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "'":
            # A character literal ('x', '\n', '\u{7f}'), or a lifetime ('a), left as is.
            m = re.match(r"'(?:\\u\{[0-9a-fA-F]+\}|\\.|[^\\'])'", text[i:])
            if m:
                out.append(" " * len(m.group(0)))
                i += len(m.group(0))
            else:
                out.append(c)
                i += 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    """(name, first line, length in lines) of every function with a body in `path`."""
    code = code_only(path.read_text(encoding="utf-8"))
    lines = code.split("\n")
    offsets = [0]
    for line in lines:
        offsets.append(offsets[-1] + len(line) + 1)
    found = []
    for number, line in enumerate(lines):
        m = FN.match(line)
        if not m:
            continue
        # The body starts at the first `{` after the signature; a `;` first means none.
        start = offsets[number] + m.end()
        depth, j, body = 0, start, None
        while j < len(code):
            ch = code[j]
            if depth == 0 and ch == ";":
                break
            if ch == "{":
                if body is None:
                    body = j
                depth += 1
            elif ch == "}":
                depth -= 1
                if depth == 0 and body is not None:
                    break
            j += 1
        if body is None:
            continue
        last = code.count("\n", 0, j)
        found.append((m.group(1), number + 1, last - number + 1))
    return found


def self_test():
    """The check fails on a function one line over the limit and passes one at it, with
    braces in strings, characters and comments that must not end a body."""
    import tempfile

    def body(lines):
        filler = ['    let s = "}}{"; // }', "    let c = '}';", '    let r = r#"}"#;']
        inner = [filler[k % 3] for k in range(lines - 2)]
        return "\n".join(inner)

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "long.rs"
        path.write_text(
            f"pub fn at_limit() {{\n{body(LIMIT)}\n}}\n\n"
            f"fn over_limit<'a>(x: &'a str) {{\n{body(LIMIT + 1)}\n}}\n"
            "fn declared();\n"
        )
        got = {(name, length) for name, _, length in functions(path)}
        want = {("at_limit", LIMIT), ("over_limit", LIMIT + 1)}
        if got != want:
            print(f"self-test: measured {sorted(got)}, expected {sorted(want)}", file=sys.stderr)
            return 1
        if main([str(path)]) != 1:
            print("self-test: a function over the limit passed", file=sys.stderr)
            return 1
    print("self-test: a function over the limit fails the check")
    return 0


def main(argv):
    if argv == ["--self-test"]:
        return self_test()
    limit = LIMIT
    if len(argv) >= 2 and argv[0] == "--max":
        limit, argv = int(argv[1]), argv[2:]
    roots = [Path(a) for a in argv] or [Path("tuner-host/src/commands")]
    files = []
    for root in roots:
        files.extend(sorted(root.rglob("*.rs")) if root.is_dir() else [root])
    over = []
    for path in files:
        for name, line, length in functions(path):
            key = f"{path.as_posix()}::{name}"
            if length > limit and key not in ALLOWED:
                over.append(f"{path.as_posix()}:{line}: fn {name} is {length} lines (limit {limit})")
            elif length <= limit and key in ALLOWED:
                print(f"note: {key} is {length} lines now: remove it from ALLOWED")
    for line in over:
        print(line, file=sys.stderr)
    if over:
        print(
            f"{len(over)} function(s) over {limit} lines: split them into named stages (STYLE.md)",
            file=sys.stderr,
        )
        return 1
    print(f"{len(files)} files, every function within {limit} lines")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
