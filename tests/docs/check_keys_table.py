#!/usr/bin/env python3
"""docs/scenes.md's key table is the scene schema: the lines between the keys:begin and
keys:end markers must be exactly what `cilium sim --keys` prints (from sim/scene_schema.c).

    check_keys_table.py CILIUM DOC          check (exit 1 with a diff when they differ)
    check_keys_table.py CILIUM DOC --fix    rewrite the table in DOC from CILIUM
"""
import difflib
import subprocess
import sys


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    cilium, doc = sys.argv[1], sys.argv[2]
    fix = "--fix" in sys.argv[3:]
    table = subprocess.run([cilium, "sim", "--keys"], check=True, capture_output=True,
                           text=True).stdout.splitlines()
    lines = open(doc, encoding="utf-8").read().split("\n")
    begin = next((i for i, l in enumerate(lines) if l.startswith("<!-- keys:begin")), None)
    end = next((i for i, l in enumerate(lines) if l.startswith("<!-- keys:end")), None)
    if begin is None or end is None or end < begin:
        print(f"{doc}: no <!-- keys:begin --> ... <!-- keys:end --> section")
        return 1
    # the begin marker may run over several lines: up to the one that closes it
    head = begin
    while "-->" not in lines[head]:
        head += 1
    current = [l for l in lines[head + 1:end] if l.strip()]
    if fix:
        out = lines[:head + 1] + [""] + table + [""] + lines[end:]
        open(doc, "w", encoding="utf-8").write("\n".join(out))
        print(f"{doc}: {len(table)} table lines written")
        return 0
    if current != table:
        sys.stdout.writelines(difflib.unified_diff([l + "\n" for l in current],
                                                   [l + "\n" for l in table],
                                                   f"{doc} (keys section)", "cilium sim --keys"))
        print(f"{doc}: the key table differs from `cilium sim --keys`; regenerate it with "
              f"tests/docs/check_keys_table.py CILIUM {doc} --fix")
        return 1
    print(f"{doc}: key table matches `cilium sim --keys` ({len(table) - 2} keys)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
