#!/usr/bin/env python3
"""Lists the functions longer than a limit, brace to brace, in the given folders.

    python3 scripts/long_functions.py [--max 80] [--top N] src crates

Exit 1 if any is over the limit. Test modules (`mod tests`) count like any other code.
A folder under `src/` also means the same folder under each workspace crate's `crates/*/src/`
(`src/control` is `crates/saac-core/src/control` since the core became its own crate); a
folder found nowhere is an error, so that a moved module is not checked as empty. A file
reached through several folders (`src` and `crates`) is counted once.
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


def folders(folder):
    """The folder, and its namesakes in the workspace's crates, that exist."""
    path = Path(folder)
    found = [path] if path.is_dir() else []
    if path.parts[:1] == ("src",):
        rest = Path(*path.parts[1:])
        found += sorted(p for p in Path("crates").glob(f"*/src/{rest}") if p.is_dir())
    return found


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
    paths = set()
    for folder in args or ["src"]:
        where = folders(folder)
        if not where:
            print(f"{folder}: no such folder (nor under crates/*/)")
            return 2
        paths.update(p.resolve().relative_to(Path.cwd().resolve()) for w in where for p in w.rglob("*.rs"))
    found = []
    for path in sorted(paths):
        found.extend((n, name, path, line) for name, line, n in functions(path))
    found.sort(reverse=True)
    for n, name, path, line in found[:top]:
        print(f"{n:4} lines  {path}:{line}  {name}")
    over = [f for f in found if f[0] > limit]
    print(f"{len(over)} function(s) over {limit} lines")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
