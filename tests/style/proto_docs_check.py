#!/usr/bin/env python3
"""Fails when a message, enum, field or enum value in idl/proto/*.proto has no comment.

Every declaration needs a `//` comment on the line directly above it, or a trailing
`//` comment on its own line (STYLE.md: "Every proto field is documented").
Usage: proto_docs_check.py SOURCE_DIR
"""
import pathlib
import re
import sys

# Statements that declare nothing a reader needs explained.
SKIP = re.compile(r"^(syntax|package|import|option|reserved|extensions)\b")
BLOCK = re.compile(r"^(message|enum|oneof|service|extend)\s+([\w.]+)\s*(?:\{|$)")
FIELD = re.compile(
    r"^(?:(?:repeated|optional|required)\s+)?"
    r"(?:map\s*<[^>]*>|[\w.]+)\s+(\w+)\s*=\s*-?\d+")
ENUM_VALUE = re.compile(r"^(\w+)\s*=\s*-?(?:0x[0-9a-fA-F]+|\d+)")


def strip_line_comment(line):
    """Returns (code, has_comment) for one line, ignoring `//` inside strings."""
    in_string = None
    for i, ch in enumerate(line):
        if in_string:
            if ch == "\\":
                continue
            if ch == in_string:
                in_string = None
        elif ch in "\"'":
            in_string = ch
        elif line.startswith("//", i):
            return line[:i].strip(), True
    return line.strip(), False


def declarations(path):
    """Yields (line number, kind, name, documented) for each declaration of `path`."""
    lines = path.read_text(encoding="utf-8").splitlines()
    stack = []  # kinds of the enclosing blocks: "message", "enum", "oneof", ...
    prev_is_comment = False
    in_block_comment = False
    for number, raw in enumerate(lines, start=1):
        text = raw.strip()
        if in_block_comment:
            if "*/" in text:
                in_block_comment = False
                prev_is_comment = True
            continue
        if text.startswith("/*"):
            in_block_comment = "*/" not in text
            prev_is_comment = not in_block_comment
            continue
        code, trailing = strip_line_comment(raw)
        if not code:
            # A comment line documents the next line; a blank line breaks the link.
            prev_is_comment = trailing
            continue
        documented = prev_is_comment or trailing
        prev_is_comment = False
        block = BLOCK.match(code)
        if block:
            kind, name = block.groups()
            if kind in ("message", "enum"):
                yield number, kind, name, documented
            stack.append(kind)
            if code.endswith("}"):
                stack.pop()
            continue
        if code.startswith("}"):
            if stack:
                stack.pop()
            continue
        if SKIP.match(code) or not stack:
            continue
        if stack[-1] == "enum":
            match = ENUM_VALUE.match(code)
            kind = "enum value"
        else:
            match = FIELD.match(code)
            kind = "field"
        if match:
            yield number, kind, match.group(1), documented


def main(argv):
    if len(argv) != 2:
        print("usage: proto_docs_check.py SOURCE_DIR", file=sys.stderr)
        return 2
    root = pathlib.Path(argv[1])
    files = sorted((root / "idl" / "proto").glob("*.proto"))
    if not files:
        print(f"proto_docs_check: no .proto files under {root / 'idl' / 'proto'}")
        return 1
    missing = []
    counts = {}
    for path in files:
        for number, kind, name, documented in declarations(path):
            counts[kind] = counts.get(kind, 0) + 1
            if not documented:
                missing.append(f"{path.relative_to(root)}:{number}: {kind} {name}")
    if missing:
        print(f"proto_docs_check: {len(missing)} declaration(s) without a comment "
              "directly above (or a trailing // on the same line):")
        for entry in missing:
            print(f"  {entry}")
        return 1
    tally = ", ".join(f"{counts.get(k, 0)} {k}s"
                      for k in ("message", "enum", "field", "enum value"))
    print(f"proto_docs_check: all documented in {len(files)} .proto files ({tally})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
