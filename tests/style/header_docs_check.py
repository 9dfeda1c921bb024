#!/usr/bin/env python3
"""Fails when a header of col's source folders does not open with a comment saying what it is.

Every .h file under idl/, envsim/, replay/, learner/, actors/ and deploy/ must
open (first non-blank line; `#pragma once` comes after) with a `//` comment that
holds at least one full sentence: a capitalised run of at least three words
ending in '.', '!' or '?' (STYLE.md: "Headers say what a thing is and what it
promises").
Usage: header_docs_check.py SOURCE_DIR
"""
import pathlib
import re
import sys

FOLDERS = ("idl", "envsim", "replay", "learner", "actors", "deploy", "python")
# A sentence: starts with a capital letter (or a quote, backtick or bracket before
# one), holds three or more words, and ends in terminal punctuation.
SENTENCE = re.compile(r"[\"'`(\[]?[A-Z][^.!?]*[.!?](?=[\s\"')\]`]|$)")
WORD = re.compile(r"[A-Za-z0-9_']+")


def opening_comment(path):
    """The text of the `//` lines that open `path`, or None when it opens otherwise."""
    lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    text = []
    for line in lines:
        stripped = line.strip()
        if not text and not stripped:
            continue
        if stripped.startswith("//"):
            text.append(stripped.lstrip("/").strip())
            continue
        break
    return " ".join(text) if text else None


def problem(path):
    """Why `path` fails the check, or None when it passes."""
    comment = opening_comment(path)
    if comment is None:
        return "does not open with a // comment"
    for match in SENTENCE.finditer(comment):
        if len(WORD.findall(match.group(0))) >= 3:
            return None
    return "opening comment has no full sentence"


def main(argv):
    if len(argv) != 2:
        print("usage: header_docs_check.py SOURCE_DIR", file=sys.stderr)
        return 2
    root = pathlib.Path(argv[1])
    headers = []
    for folder in FOLDERS:
        headers += [p for p in sorted((root / folder).rglob("*.h"))
                    if "build" not in p.relative_to(root).parts]
    if not headers:
        print(f"header_docs_check: no headers under {root}")
        return 1
    bad = [(p, why) for p in headers if (why := problem(p))]
    if bad:
        print(f"header_docs_check: {len(bad)} of {len(headers)} header(s) do not open with a "
              "// comment of at least one full sentence:")
        for path, why in bad:
            print(f"  {path.relative_to(root)}: {why}")
        return 1
    print(f"header_docs_check: all {len(headers)} headers open with a comment saying what they are")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
