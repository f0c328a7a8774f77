#!/usr/bin/env python3
"""Lists the functions longer than a limit, brace to brace, in the given folders.

    python3 scripts/long_functions.py [--max 80] [--top N] src/engine src/control

Exit 1 if any is over the limit. Test modules (`mod tests`) count like any other code.
"""

import re
import sys
from pathlib import Path

FN = re.compile(r"^\s*(?:pub(?:\([^)]*\))?\s+)?(?:const\s+)?(?:async\s+)?(?:unsafe\s+)?fn\s+(\w+)")


def code_only(line):
    line = re.sub(r'"(?:[^"\\]|\\.)*"', '""', line)
    line = re.sub(r"'(?:[^'\\]|\\.)'", "''", line)
    return line.split("//", 1)[0]


def functions(path):
    lines = path.read_text().splitlines()
    i = 0
    while i < len(lines):
        m = FN.match(lines[i])
        if not m:
            i += 1
            continue
        depth, opened, j = 0, False, i
        while j < len(lines):
            code = code_only(lines[j])
            if not opened and ";" in code and "{" not in code:
                break  # a declaration without a body (a trait's)
            depth += code.count("{") - code.count("}")
            opened = opened or "{" in code
            if opened and depth <= 0:
                yield m.group(1), i + 1, j - i + 1
                break
            j += 1
        i += 1


def main():
    args = sys.argv[1:]
    limit, top = 80, 5
    if "--max" in args:
        k = args.index("--max")
        limit = int(args[k + 1])
        del args[k : k + 2]
    if "--top" in args:
        k = args.index("--top")
        top = int(args[k + 1])
        del args[k : k + 2]
    found = []
    for folder in args or ["src"]:
        for path in sorted(Path(folder).rglob("*.rs")):
            found.extend((n, name, path, line) for name, line, n in functions(path))
    found.sort(reverse=True)
    for n, name, path, line in found[:top]:
        print(f"{n:4} lines  {path}:{line}  {name}")
    over = [f for f in found if f[0] > limit]
    print(f"{len(over)} function(s) over {limit} lines")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
