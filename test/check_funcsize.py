#!/usr/bin/env python3
"""Function size limits (docs/architecture.md): no function longer than 120 lines in src/ and sim/,
150 in cli/. A function is a definition whose body opens with '{' in column 0 and closes with '}'
in column 0 (the house style); its length counts the lines from the signature's first line to the
closing brace. Prints file:line for every function over its limit and exits 1; with --top N, lists
the N longest functions."""
import glob
import re
import sys

LIMITS = (("src/", 120), ("sim/", 120), ("cli/", 150))


def functions(path):
    with open(path, encoding="utf-8", errors="replace") as f:
        lines = f.read().split("\n")
    out = []
    i = 0
    while i < len(lines):
        if lines[i] == "{":
            # the signature: walk back over its lines to the one starting in column 0
            j = i - 1
            while j > 0 and (lines[j].startswith((" ", "\t")) or lines[j] == ""):
                j -= 1
            sig = lines[j]
            name = re.search(r"([A-Za-z_][A-Za-z0-9_]*)\s*\(", sig)
            k = i + 1
            while k < len(lines) and lines[k] != "}":
                k += 1
            if name and not sig.startswith(("#", "typedef", "struct", "enum", "static const")):
                out.append((name.group(1), j + 1, k - j + 1))
            i = k
        i += 1
    return out


def main():
    top = 0
    if len(sys.argv) == 3 and sys.argv[1] == "--top":
        top = int(sys.argv[2])
    files = sorted(glob.glob("src/**/*.c", recursive=True) + glob.glob("sim/**/*.c", recursive=True)
                   + glob.glob("cli/**/*.c", recursive=True))
    allf, bad = [], 0
    for path in files:
        limit = next(l for p, l in LIMITS if path.startswith(p))
        for name, line, n in functions(path):
            allf.append((n, path, line, name))
            if n > limit and not top:
                print(f"{path}:{line}: {name}() has {n} lines (limit {limit})")
                bad += 1
    if top:
        for n, path, line, name in sorted(allf, reverse=True)[:top]:
            print(f"{n:5d}  {path}:{line}: {name}()")
        return 0
    if bad:
        print(f"check-funcsize: {bad} functions over the limit")
        return 1
    print(f"check-funcsize: {len(allf)} functions in {len(files)} files within 120 (src/, sim/) "
          f"and 150 (cli/) lines")
    return 0


if __name__ == "__main__":
    sys.exit(main())
