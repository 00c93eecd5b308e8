#!/usr/bin/env python3
"""check_docs.py [--root DIR] [--no-git]: the manual's links and the code's citations resolve.

Checks, over the source tree (tracked files when it is a git work tree):
  1. every relative link and image in README.md and docs/*.md names an existing file, and its
     #anchor an existing heading of that file (GitHub's heading slugs);
  2. every "docs/X.md" that a source file (*.c, *.h, *.py, *.sh, CMake, JSON, .ld) mentions exists,
     and every "docs/X.md section N" (or "sections N-M", "sections N, M", "section \"Title\"")
     names a heading of it: "N" matches a heading numbered N ("## 2. Instructions",
     "### 2.1 Instruction codes"), "Title" a heading with that text;
  3. every README "Title" a source file cites is a heading of README.md;
  4. no file cites the team's notes outside the repository (their file names or their folder).
Prints one line per problem (file:line: what) and exits 1 if there is any, else 0.
Standard library only.
"""
import argparse
import bisect
import os
import re
import subprocess
import sys

# The notes kept outside the repository, spelled so that this file does not match itself.
OUTSIDE = [n + ".md" for n in ("DESIGN", "PROTOCOL", "MODEL", "FIRMWARE")] + [
    "../" + "shared", "/work/" + "shared"]
# Files allowed to name them: the script that rewrites the old citations, and this test.
OUTSIDE_EXEMPT = ("tools/fix-doc-citations.sh", "tests/docs/")
CODE_EXT = (".c", ".h", ".py", ".sh", ".cmake", ".json", ".txt", ".ld")
NUM = r"\d+(?:\.\d+)*"
CITE = re.compile(r'docs/([A-Za-z0-9_.-]+\.md)(?: (sections?) ("([^"\n]+)"|' + NUM +
                  r"(?:(?:-| ?, ?| and )" + NUM + r")*))?")
README_CITE = re.compile(r'README "(?:## )?([^"\n]+)"')
# A comment continuing on the next line: the break and the next line's comment marker.
CONTINUATION = re.compile(r"[ \t]*\n[ \t]*(?:\*(?!/)|#|//)?[ \t]*")
LINK = re.compile(r"!?\[[^\]]*\]\(\s*([^)\s]+)(?:\s+\"[^\"]*\")?\s*\)")


def list_files(root, use_git):
    if use_git:
        try:
            out = subprocess.run(["git", "-C", root, "ls-files", "-z"], check=True,
                                 capture_output=True).stdout
            return sorted(p for p in out.decode().split("\0") if p)
        except (OSError, subprocess.CalledProcessError):
            pass
    files = []
    for d, dirs, names in os.walk(root):
        dirs[:] = [x for x in dirs if x not in (".git", "build") and not x.startswith("build")]
        for n in names:
            files.append(os.path.relpath(os.path.join(d, n), root))
    return sorted(files)


def read_text(path):
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError:
        return None
    if b"\0" in data:
        return None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return None


def strip_code(md):
    """Markdown without fenced blocks and inline code (kept as blank lines for line numbers)."""
    out, fenced = [], False
    for line in md.split("\n"):
        if line.lstrip().startswith("```"):
            fenced = not fenced
            out.append("")
            continue
        out.append("" if fenced else re.sub(r"`[^`\n]*`", "", line))
    return "\n".join(out)


def headings(md):
    """(text, slug) of every heading outside fenced code, slugs as GitHub makes them."""
    result, seen = [], {}
    for line in strip_code_keep_text(md).split("\n"):
        m = re.match(r"^(#{1,6})\s+(.*?)\s*#*\s*$", line)
        if not m:
            continue
        text = m.group(2).strip()
        plain = re.sub(r"[`*]|<[^>]*>", "", text)
        slug = re.sub(r"[^\w\- ]", "", plain.lower()).replace(" ", "-")
        n = seen.get(slug, 0)
        seen[slug] = n + 1
        result.append((plain, slug if n == 0 else "%s-%d" % (slug, n)))
    return result


def strip_code_keep_text(md):
    out, fenced = [], False
    for line in md.split("\n"):
        if line.lstrip().startswith("```"):
            fenced = not fenced
            out.append("")
            continue
        out.append("" if fenced else line)
    return "\n".join(out)


def has_numbered(heads, num):
    return any(re.match(re.escape(num) + r"(\.|\s|$)", t) and
               not re.match(re.escape(num) + r"\.\d", t) for t, _ in heads)


def has_title(heads, title):
    for t, _ in heads:
        if t == title or re.sub(r"^\d+(\.\d+)*\.?\s+", "", t) == title:
            return True
    return False


def line_of(text, pos):
    return text.count("\n", 0, pos) + 1


def normalise(text):
    """Comment continuations joined into one space; returns the text and an offset map."""
    pieces, starts, orig, last = [], [], [], 0
    for m in CONTINUATION.finditer(text):
        pieces.append(text[last:m.start()])
        pieces.append(" ")
        last = m.end()
    pieces.append(text[last:])
    # map normalised offsets back: accumulate piece lengths against original offsets
    norm_pos, orig_pos, last = 0, 0, 0
    for m in CONTINUATION.finditer(text):
        seg = m.start() - last
        starts.append(norm_pos)
        orig.append(last)
        norm_pos += seg + 1
        last = m.end()
    starts.append(norm_pos)
    orig.append(last)
    return "".join(pieces), starts, orig


def orig_offset(starts, orig, pos):
    i = bisect.bisect_right(starts, pos) - 1
    return orig[i] + (pos - starts[i])


def check(root, use_git):
    problems = []
    files = list_files(root, use_git)
    docs = {}

    def doc_heads(rel):
        if rel not in docs:
            text = read_text(os.path.join(root, rel))
            docs[rel] = None if text is None else headings(text)
        return docs[rel]

    # 1. links of the manual
    manual = [f for f in files if f == "README.md" or re.match(r"docs/[^/]+\.md$", f)]
    for rel in manual:
        text = read_text(os.path.join(root, rel))
        if text is None:
            continue
        body = strip_code(text)
        for m in LINK.finditer(body):
            target = m.group(1)
            if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.I):
                continue  # http:, https:, mailto:
            path, _, anchor = target.partition("#")
            where = "%s:%d" % (rel, line_of(body, m.start()))
            dest = os.path.normpath(os.path.join(os.path.dirname(rel), path)) if path else rel
            if dest.startswith(".."):
                problems.append("%s: link %s leaves the repository" % (where, target))
                continue
            if path and not os.path.exists(os.path.join(root, dest)):
                problems.append("%s: link %s: no file %s" % (where, target, dest))
                continue
            if anchor:
                heads = doc_heads(dest) if dest.endswith(".md") else None
                if heads is None or anchor not in [s for _, s in heads]:
                    problems.append("%s: link %s: no heading #%s in %s" % (where, target, anchor,
                                                                          dest))

    # 2-4. citations in the code, and the outside notes anywhere
    readme_heads = doc_heads("README.md") or []
    for rel in files:
        text = read_text(os.path.join(root, rel))
        if text is None:
            continue
        if not rel.startswith(OUTSIDE_EXEMPT):
            for name in OUTSIDE:
                for m in re.finditer(re.escape(name), text):
                    problems.append("%s:%d: cites %s, a file outside the repository (cite "
                                    "docs/ instead)" % (rel, line_of(text, m.start()), name))
        code = (rel.endswith(CODE_EXT) or os.path.basename(rel) == "CMakeLists.txt") and \
            not rel.startswith(OUTSIDE_EXEMPT)
        if not code:
            continue
        norm, starts, orig = normalise(text)
        for m in CITE.finditer(norm):
            where = "%s:%d" % (rel, line_of(text, orig_offset(starts, orig, m.start())))
            doc = "docs/" + m.group(1)
            heads = doc_heads(doc) if doc in files or os.path.exists(os.path.join(root, doc)) \
                else None
            if heads is None:
                problems.append("%s: cites %s, which does not exist" % (where, doc))
                continue
            if m.group(4):
                if not has_title(heads, m.group(4)):
                    problems.append('%s: cites %s section "%s": no such heading' %
                                    (where, doc, m.group(4)))
            elif m.group(3):
                nums = re.findall(NUM, m.group(3))
                for n in nums:
                    if not has_numbered(heads, n):
                        problems.append("%s: cites %s section %s: no such heading" %
                                        (where, doc, n))
        for m in README_CITE.finditer(norm):
            if not has_title(readme_heads, m.group(1)):
                where = "%s:%d" % (rel, line_of(text, orig_offset(starts, orig, m.start())))
                problems.append('%s: cites README "%s": no such heading in README.md' %
                                (where, m.group(1)))
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                   "..", ".."))
    ap.add_argument("--no-git", action="store_true", help="walk the tree instead of git ls-files")
    args = ap.parse_args()
    root = os.path.abspath(args.root)
    problems = check(root, not args.no_git)
    for p in problems:
        print(p)
    if problems:
        print("check_docs: %d problems" % len(problems))
        return 1
    print("check_docs: every link and citation resolves")
    return 0


if __name__ == "__main__":
    sys.exit(main())
