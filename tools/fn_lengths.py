#!/usr/bin/env python3
"""Lists the longest C functions and files of the program's folders.

    tools/fn_lengths.py [--top N] [--over LINES] [FOLDER...]

A function is counted from its signature's first line to its closing brace
in column 0 (the code's own layout: the opening brace of a function stands
alone in column 0). Defaults: the folders core model analysis render app,
the 10 longest functions, then every file of more than 600 lines.
"""
import argparse
import os
import re
import sys

SIG = re.compile(r'^[A-Za-z_][\w \t\*]*?\b(\w+)\s*\(')


def functions(path):
    with open(path, encoding='utf-8', errors='replace') as f:
        lines = f.read().split('\n')
    out = []
    for i, line in enumerate(lines):
        if line != '{':
            continue
        # the signature: walk back to the line that starts it in column 0
        j = i - 1
        while j >= 0 and lines[j][:1] in (' ', '\t') and lines[j].strip():
            j -= 1
        m = SIG.match(lines[j]) if j >= 0 else None
        if not m or lines[j].startswith(('typedef', 'struct', 'enum', 'union', 'static const', 'const')) \
                and '(' not in lines[j]:
            continue
        k = i + 1
        while k < len(lines) and lines[k] != '}':
            k += 1
        out.append((k - j + 1, m.group(1), path, j + 1))
    return out, len(lines) - (1 if lines and lines[-1] == '' else 0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--top', type=int, default=10)
    ap.add_argument('--over', type=int, default=0, help='list every function longer than this')
    ap.add_argument('--file-limit', type=int, default=600)
    ap.add_argument('folders', nargs='*', default=['core', 'model', 'analysis', 'render', 'app'])
    a = ap.parse_args()
    fns, files = [], []
    for d in a.folders:
        for root, _, names in os.walk(d):
            for n in sorted(names):
                if n.endswith(('.c', '.h')):
                    p = os.path.join(root, n)
                    f, nl = functions(p)
                    fns += f
                    files.append((nl, p))
    fns.sort(reverse=True)
    shown = [x for x in fns if x[0] > a.over] if a.over else fns[:a.top]
    for n, name, p, line in shown:
        print(f'{n:5d}  {name}  {p}:{line}')
    big = sorted([x for x in files if x[0] > a.file_limit], reverse=True)
    if big:
        print(f'files over {a.file_limit} lines:')
        for n, p in big:
            print(f'{n:5d}  {p}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
