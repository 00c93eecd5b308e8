#!/usr/bin/env bash
# Rewrite the code's citations of the team's design notes (kept outside the repository) and of
# the old README manual's sections into citations of the manual in docs/:
#     docs/X.md section N          (numbered sections: docs/model.md section 1.5)
#     docs/X.md section "Title"    (titled sections: docs/cli.md section "cilium sim")
# Every target heading exists in docs/ (tests/docs/check_docs.py checks it). Idempotent: a
# second run changes nothing, since no rewritten text matches a pattern again. A C comment line
# that a longer citation pushes past the 100-column limit is re-wrapped (see below).
# Usage: tools/fix-doc-citations.sh [--dry-run]
set -euo pipefail
cd "$(dirname "$0")/.."

dry=0
if [ "${1:-}" = "--dry-run" ]; then dry=1; fi

# Files that may cite: tracked files outside the manual, this script and the docs test.
mapfile -t files < <(git grep -lE 'DESIGN\.md|PROTOCOL\.md|MODEL\.md|FIRMWARE\.md|README' -- \
  ':!README.md' ':!CHANGELOG.md' ':!docs/' ':!tools/fix-doc-citations.sh' ':!tests/docs/' \
  ':!*.png' || true)
if [ ${#files[@]} -eq 0 ]; then
  echo "fix-doc-citations: nothing to rewrite"
  exit 0
fi

# A list of section numbers: "1-2", "3.1-3.2", "3.4, 2.4", "3.3 and 4".
NUM='[0-9]+(\.[0-9]+)*'
LIST="$NUM((-| ?, ?| and )$NUM)+"

script=$(cat <<EOF
# ---- multi-line citations (a line break inside the quoted title) ----
/\(README "Beam\$/{N;s/\(README "Beam\n( \* )solver", /(docs\/scenes.md section "Keys";\n\1/}

# ---- lines that would not fit in 100 columns otherwise ----
s/^\/\* ---- Byte stuffing \(PROTOCOL\.md 1\.6\) -+ \*\/\$/\/* ---- Byte stuffing (docs\/protocol.md section 1.6) ---- *\//
s/^( *)(const uint8_t b\[4\] = \{[^}]*\};) \/\* 0xFDFFFF00 of PROTOCOL\.md 1\.6 \*\/\$/\1\/* 0xFDFFFF00 of docs\/protocol.md section 1.6 *\/\n\1\2/

# ---- the old README's sections ----
s/\(README, Bus layer and ports\)/(docs\/protocol.md section 5.3)/g
s/documented in README "(## )?Simulator"/documented in docs\/scenes.md section "Keys"/g
s/host link; see README "Firmware"/host link; see docs\/firmware.md section 5.2/g
s/(the )?README's "Firmware" section/docs\/firmware.md section 5/g
s/(in )?the README \("Firmware"\)/in docs\/firmware.md section 5/g
s/README "(## )?Firmware"/docs\/firmware.md section 5/g
s/README "(## )?Mock XL430"/docs\/protocol.md section 8.3/g
s/README "(## )?Simulator"/docs\/cli.md section "cilium sim"/g
s/README "(## )?Sweeps and figures"/docs\/cli.md section "cilium sweep"/g
s/README "(## )?Beam solver"/docs\/model.md section 3/g
s/README "(## )?Bus layer and ports"/docs\/protocol.md section 7/g
s/README "(## )?Protocol 2.0 codec"/docs\/protocol.md section 6/g
s/README "(## )?Driving the rig[^"]*"/docs\/cli.md section "cilium drive"/g
s/README "(## )?Benchmarks and stress tests"/docs\/cli.md section "cilium bench"/g
s/README "(## )?(Building by hand|Dependencies)"/docs\/design.md section 7/g

# ---- the design notes: where a citation deserves a finer section ----
s/Laws \(MODEL\.md section 1\)/Laws (docs\/model.md section 1.5)/g
s/negative-stiffness band \(MODEL\.md section 1\)/negative-stiffness band (docs\/model.md section 1.7)/g
s/exact RFT integrals of MODEL\.md:/exact RFT integrals of docs\/model.md section 1.2:/g
s/coefficients per link \(MODEL\.md 2\)/coefficients per link (docs\/model.md section 2.2)/g
s/Everything from MODEL\.md:/Everything from docs\/model.md section 1:/g
s/straight from MODEL\.md and/straight from docs\/model.md section 1 and/g
s/2 bad usage or input \(DESIGN\.md section 4\)/2 bad usage or input (docs\/cli.md section "Exit status")/g
s/scene files \(DESIGN\.md section 4\)/scene files (docs\/scenes.md section "Loading")/g

# ---- FIRMWARE: its sections moved (most specific first) ----
s/FIRMWARE\.md (section )?6\.7/docs\/firmware.md section 4.4/g
s/FIRMWARE\.md (sections? )?1\b/docs\/firmware.md section 3/g
s/FIRMWARE\.md (sections? )?2\b/docs\/firmware.md section 4.1/g
s/FIRMWARE\.md (sections? )?3\b/docs\/firmware.md section 4.3/g
s/FIRMWARE\.md (sections? )?4\b/docs\/firmware.md section 4.2/g
s/FIRMWARE\.md (sections? )?5\b/docs\/firmware.md section 3.1/g
s/FIRMWARE\.md (sections? )?6(\.[0-9]+)?/docs\/firmware.md section 4.4/g
s/FIRMWARE\.md (sections? )?7\b/docs\/firmware.md section 6/g
s/FIRMWARE\.md (sections? )?8(\.[0-9]+)?/docs\/flashing.md/g
s/FIRMWARE\.md/docs\/firmware.md/g

# ---- MODEL: sections 1-3 keep their numbers; 4 (interactions) is section 5 ----
s/MODEL\.md (sections? )?4(\.[0-9]+)?/docs\/model.md section 5/g
s/MODEL\.md (sections? )?($LIST)/docs\/model.md sections \2/g
s/MODEL\.md (section )?($NUM)/docs\/model.md section \2/g
s/MODEL\.md/docs\/model.md/g

# ---- PROTOCOL and DESIGN: the same numbers ----
s/PROTOCOL\.md (sections? )?($LIST)/docs\/protocol.md sections \2/g
s/PROTOCOL\.md (section )?($NUM)/docs\/protocol.md section \2/g
s/PROTOCOL\.md/docs\/protocol.md/g
s/DESIGN\.md (sections? )?($LIST)/docs\/design.md sections \2/g
s/DESIGN\.md (section )?($NUM)/docs\/design.md section \2/g
s/DESIGN\.md/docs\/design.md/g
EOF
)

changed=()
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
for f in "${files[@]}"; do
  [ -f "$f" ] || continue
  sed -E "$script" "$f" > "$tmp"
  if ! cmp -s "$tmp" "$f"; then
    changed+=("$f")
    if [ $dry -eq 1 ]; then
      diff -u "$f" "$tmp" || true
    else
      cat "$tmp" > "$f" # in place, keeping the file's mode
    fi
  fi
done

# A C comment paragraph that a longer citation pushed past 100 columns is re-wrapped, that
# paragraph only (up to an indented, list or blank comment line), never inside a citation.
# (clang-format's own reflow would also run formulas and hand-made layout together.)
if [ $dry -eq 0 ] && [ ${#changed[@]} -gt 0 ]; then
  python3 - "${changed[@]}" <<'PY'
import re, sys
LIMIT = 100
CITE = re.compile(r'docs/[A-Za-z0-9_.-]+\.md( sections? ("[^"]*"|[0-9][0-9.]*((-| ?, ?| and )[0-9][0-9.]*)*))?')
MARK = re.compile(r'^( *)(/\*|\*(?!/))( *)')

def tokens(text):
    # words, a citation kept whole, a closing */ glued to the word before it
    text = CITE.sub(lambda c: c.group(0).replace(' ', '\0'), text)
    words = text.split()
    if len(words) > 1 and words[-1] == '*/':
        words[-2:] = [words[-2] + ' */']
    return [w.replace('\0', ' ') for w in words]

for path in sys.argv[1:]:
    if not path.endswith(('.c', '.h')):
        continue
    lines = open(path).read().split('\n')
    out, i, touched = [], 0, False
    while i < len(lines):
        line = lines[i]
        m = MARK.match(line)
        if len(line) <= LIMIT or not m or 'docs/' not in line:
            out.append(line)
            i += 1
            continue
        # the paragraph: this line and the plain continuation lines after it
        if m.group(2) == '/*':
            cont = m.group(1) + ' * '
        else:
            cont = m.group(1) + '*' + m.group(3) + ('  ' if line[m.end():].startswith('- ') else '')
        words, j = tokens(line[m.end():]), i + 1
        while not line.rstrip().endswith('*/') and j < len(lines):
            nxt = lines[j]
            if not nxt.startswith(cont) or nxt[len(cont):len(cont) + 1] in ('', ' ', '-', '*'):
                break
            words += tokens(nxt[len(cont):])
            j += 1
            if nxt.rstrip().endswith('*/'):
                break
        # greedy re-wrap of that paragraph only
        cur = line[:m.end()]
        first = True
        for w in words:
            if not first and len(cur) + 1 + len(w) > LIMIT and cur.strip() not in ('/*', '*'):
                out.append(cur)
                cur = cont + w
            else:
                cur = cur + ('' if first else ' ') + w
            first = False
        out.append(cur)
        touched = True
        i = j
    if touched:
        open(path, 'w').write('\n'.join(out))
PY
  if command -v clang-format > /dev/null; then
    cfiles=()
    for f in "${changed[@]}"; do
      case "$f" in *.c | *.h) cfiles+=("$f") ;; esac
    done
    if [ ${#cfiles[@]} -gt 0 ] && ! clang-format --dry-run -Werror "${cfiles[@]}" 2> /dev/null; then
      echo "fix-doc-citations: some rewritten files differ from .clang-format (tools/check-format.sh)" >&2
    fi
  fi
fi

if [ $dry -eq 1 ]; then
  echo "fix-doc-citations: ${#changed[@]} files would change"
else
  echo "fix-doc-citations: ${#changed[@]} files changed"
fi
