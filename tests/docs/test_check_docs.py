#!/usr/bin/env python3
"""test_check_docs.py: check_docs.py fails on each kind of broken reference and passes a tree
that has none. A small tree is written to a temporary directory and checked without git: a
good tree (no problem), then one defect at a time, each of which must be reported (and nothing
else). Standard library only."""
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_docs  # noqa: E402

GOOD = {
    "README.md": "# demo\n\nRead [the design](docs/design.md), [a section](docs/design.md#21-codes)"
                 " and ![a picture](docs/figures/a.png).\n\n## Two commands\n\n"
                 "```sh\n[not a link](nowhere.md)\n```\n",
    "docs/design.md": "# Design\n\n## 1. Overview\n\nSee [cli](cli.md#cilium-sim) and "
                      "[below](#21-codes).\n\n## 2. Wire\n\n### 2.1 Codes\n",
    "docs/cli.md": "# CLI\n\n## cilium sim\n\n## Exit status\n",
    "docs/figures/a.png": "",
    "common/x.h": "/* x.h: the codec (docs/design.md section 2.1; docs/design.md sections 1-2,\n"
                  " * docs/design.md\n * section 2.1) and docs/cli.md section \"Exit status\";"
                  " README \"Two commands\". */\n",
    "tools/t.py": "# see docs/cli.md section \"cilium sim\"\n",
}

# One defect each: (file, new content or None to delete, text the report must contain).
DEFECTS = [
    ("README.md", GOOD["README.md"].replace("docs/design.md)", "docs/desing.md)"),
     "no file docs/desing.md"),
    ("docs/design.md", GOOD["docs/design.md"].replace("cli.md#cilium-sim", "cli.md#cilium-sims"),
     "no heading #cilium-sims"),
    ("docs/design.md", GOOD["docs/design.md"].replace("(#21-codes)", "(#22-codes)"),
     "no heading #22-codes"),
    ("docs/figures/a.png", None, "no file docs/figures/a.png"),
    ("common/x.h", GOOD["common/x.h"].replace("sections 1-2", "sections 1-3"),
     "section 3: no such heading"),
    ("common/x.h", GOOD["common/x.h"].replace(" * section 2.1)", " * section 2.2)"),
     "section 2.2: no such heading"),
    ("tools/t.py", '# see docs/cli.md section "cilium simm"\n', 'section "cilium simm"'),
    ("tools/t.py", "# see docs/nope.md\n", "docs/nope.md, which does not exist"),
    ("tools/t.py", '# see README "Three commands"\n', 'README "Three commands"'),
    ("tools/t.py", "# see " + "MODEL" + ".md section 1\n", "a file outside the repository"),
    ("docs/cli.md", GOOD["docs/cli.md"] + "\nNotes in ../" + "shared/x.md.\n",
     "a file outside the repository"),
]


def write_tree(root, files):
    for rel, text in files.items():
        path = os.path.join(root, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as f:
            f.write(text)


def main():
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        good = os.path.join(tmp, "good")
        write_tree(good, GOOD)
        problems = check_docs.check(good, use_git=False)
        if problems:
            print("FAIL: the good tree reports", problems)
            failures += 1
        for i, (rel, text, expect) in enumerate(DEFECTS):
            root = os.path.join(tmp, "bad%d" % i)
            files = dict(GOOD)
            if text is None:
                del files[rel]
            else:
                files[rel] = text
            write_tree(root, files)
            problems = check_docs.check(root, use_git=False)
            if len(problems) != 1 or expect not in problems[0]:
                print("FAIL: defect %d (%s): expected one report containing %r, got %r" %
                      (i, rel, expect, problems))
                failures += 1
    if failures:
        print("test_check_docs: %d failures" % failures)
        return 1
    print("test_check_docs: the good tree passes, %d defects each reported" % len(DEFECTS))
    return 0


if __name__ == "__main__":
    sys.exit(main())
