#!/usr/bin/env python3
"""Lists the C++ functions longer than a limit (STYLE.md: "a function past ~150 lines is a plan
that has not been split yet"), for align/, apps/pipeline/ and core/ by default.

Usage: python3 tools/function_lengths.py [--max LINES] [--all] [FOLDER...]

A brace-counting pass, not a parser: comments, string and character literals (raw strings too)
are blanked, then every `{` is classed by the text before it since the last `;`, `{` or `}`: a
namespace, class, struct, union, enum or `extern "C"` opens a scope that may hold functions; a
`{` after `=`, `return`, `(`, `,` or `[...]` is an initializer or a lambda inside whatever holds
it; any other `{` at scope level opens a function body, and everything up to its `}` (lambdas
and local classes included) counts as that function's lines, from the line of its name.

A function may be longer when the comment just above it says why, with the words "longer than
150 lines" in it. Exits 1 and names each other function over the limit (FILE:LINE: NAME is N
lines); with --all prints every function's length, longest first.
"""
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_FOLDERS = ["align", "apps/pipeline", "core"]
EXTENSIONS = (".cpp", ".hpp", ".h", ".cc")
EXEMPTION = "longer than 150 lines"
SCOPE_KEYWORDS = re.compile(r"\b(namespace|class|struct|union|enum)\b|extern\s*\"C\"")


def blank_literals(text):
    """`text` with comments and literals replaced by spaces (newlines kept, so lines still count)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "R" and text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = text.find(")" + m.group(1) + '"', i)
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append('""' + re.sub(r"[^\n]", " ", text[i + 2:j]))
            i = j
        elif c in "\"'":
            # A digit separator (1'000) is no character literal.
            if c == "'" and i > 0 and text[i - 1].isalnum() and i + 1 < n and text[i + 1].isalnum():
                out.append(" ")
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + " " * (min(j, n) - i - 1) + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def function_name(head):
    """The name before the parameter list in `head` (the text before a function's `{`)."""
    head = re.sub(r"\s+", " ", head).strip()
    init = re.match(r"(.*?\))\s*:\s*[\w:]+\s*[({]", head)  # a constructor: drop its initializer list
    if init:
        head = init.group(1)
    depth = 0
    for k in range(len(head) - 1, -1, -1):  # the '(' of the parameter list: the first at depth 0 from the right
        ch = head[k]
        if ch == ")":
            depth += 1
        elif ch == "(":
            depth -= 1
            if depth == 0:
                # Skip a constructor's initializer list: "A::A(int x) : b_(x), c_(y)".
                before = head[:k].rstrip()
                m = re.search(r"([\w:~<>]+|operator\s*\S+)$", before)
                name = m.group(1) if m else before[-40:]
                colon = re.search(r"\)\s*:\s*[\w:]+$", before)
                if colon is None:
                    return name
    m = re.search(r"([\w:~]+)\s*\(", head)
    return m.group(1) if m else head[:60]


def functions(path):
    """(first line, last line, name, comment above) of every function body in the file."""
    with open(path, encoding="utf-8", errors="replace") as f:
        original = f.read()
    text = blank_literals(original)
    lines = original.split("\n")
    stack = []  # per open brace: "scope", "body" (a function's), or "inner"
    found = []
    start = 0  # where the current statement's text began
    body_start = None
    for i, ch in enumerate(text):
        if ch in ";":
            start = i + 1
        elif ch == "{":
            head = text[start:i]
            inside_body = any(kind in ("body", "inner") for kind, _ in stack)
            stripped = head.strip()
            if inside_body:
                stack.append(("inner", i))
            elif SCOPE_KEYWORDS.search(head) and "(" not in head.split("{")[0][-1:]:
                stack.append(("scope", i))
            elif not stripped or re.search(r"(=|\breturn|\(|,|\[[^\]]*\]\s*(\([^)]*\))?\s*(mutable\s*)?)$", stripped):
                stack.append(("inner", i))  # an initializer or a lambda at scope level
            elif ")" in stripped:
                stack.append(("body", i))
                name_offset = start + (len(head) - len(head.lstrip()))
                body_start = (text.count("\n", 0, name_offset) + 1, function_name(head), name_offset)
                stack[-1] = ("body", body_start)
            else:
                stack.append(("inner", i))
            start = i + 1
        elif ch == "}":
            if stack:
                kind, info = stack.pop()
                if kind == "body":
                    first, name, offset = info
                    last = text.count("\n", 0, i) + 1
                    # The comment lines just above the function's first line.
                    k = first - 2
                    comment = []
                    while k >= 0 and lines[k].strip().startswith(("//", "/*", "*")):
                        comment.append(lines[k])
                        k -= 1
                    found.append((first, last, name, "\n".join(comment)))
            start = i + 1
    return found


def main(argv):
    limit = 150
    show_all = False
    folders = []
    args = list(argv)
    while args:
        a = args.pop(0)
        if a == "--max":
            limit = int(args.pop(0))
        elif a == "--all":
            show_all = True
        else:
            folders.append(a)
    folders = folders or DEFAULT_FOLDERS
    rows = []
    for folder in folders:
        base = folder if os.path.isabs(folder) else os.path.join(ROOT, folder)
        for dirpath, _, files in os.walk(base):
            for name in sorted(files):
                if not name.endswith(EXTENSIONS):
                    continue
                path = os.path.join(dirpath, name)
                for first, last, fname, comment in functions(path):
                    rows.append((last - first + 1, os.path.relpath(path, ROOT), first, fname, EXEMPTION in comment))
    rows.sort(reverse=True)
    if show_all:
        for length, path, first, fname, exempt in rows:
            print(f"{length:5d}  {path}:{first}: {fname}{'  (comment says why)' if exempt else ''}")
        return 0
    over = [r for r in rows if r[0] > limit and not r[4]]
    for length, path, first, fname, _ in over:
        print(f"{path}:{first}: {fname} is {length} lines (over {limit}); split it into named phases, or "
              f"say in the comment above it why it is {EXEMPTION}")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
