#!/usr/bin/env bash
# test_install.sh BUILD_DIR WORK_DIR: cmake --install into a staging prefix and cpack's .deb.
#  - the prefix holds bin/cilium, a man page per subcommand (rendered by man without a
#    warning), a bash completion that completes the subcommands, the scenes and the docs;
#  - the installed cilium finds an installed scene by name (one that exists only there);
#  - the .deb declares its dependencies, passes lintian (no error), and, extracted, its cilium
#    prints its version and runs the rig scene by name.
set -euo pipefail
build=$(cd "$1" && pwd)
work=$2
rm -rf "$work"
mkdir -p "$work"
fail=0
check() { # description, then the command
  local what=$1
  shift
  if "$@" >"$work/last.log" 2>&1; then
    echo "ok: $what"
  else
    echo "FAIL: $what"
    sed 's/^/    /' "$work/last.log" | head -20
    fail=1
  fi
}

prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" >"$work/install.log"
check "bin/cilium installed" test -x "$prefix/bin/cilium"
check "scenes installed" test -f "$prefix/share/cilium/scenes/rig.json"
check "docs installed" test -f "$prefix/share/cilium/docs/outputs.md" -a -f "$prefix/share/cilium/README.md"
check "bash completion installed" test -f "$prefix/share/bash-completion/completions/cilium"
for sub in "" -sim -sweep -bench -drive -mock -replay -ports; do
  page=$prefix/share/man/man1/cilium$sub.1.gz
  check "man page cilium$sub.1.gz renders without a warning" \
    bash -c "test -f '$page' && out=\$(MANWIDTH=80 man --warnings -l '$page' 2>&1 >/dev/null) && test -z \"\$out\""
done
check "man cilium-sim holds the sim help's options" \
  bash -c "zcat '$prefix/share/man/man1/cilium-sim.1.gz' | grep -q -- '--max-output'"
check "bash completion: 'cilium s' offers sim and sweep" bash -c "
  source '$prefix/share/bash-completion/completions/cilium'
  COMP_WORDS=(cilium s); COMP_CWORD=1; _cilium
  [[ \" \${COMPREPLY[*]} \" == *' sim '* && \" \${COMPREPLY[*]} \" == *' sweep '* ]]"
check "bash completion: 'cilium sim --fo' offers --force" bash -c "
  source '$prefix/share/bash-completion/completions/cilium'
  COMP_WORDS=(cilium sim --fo); COMP_CWORD=2; _cilium
  [[ \" \${COMPREPLY[*]} \" == *' --force '* ]]"

# a scene only the installed tree has: found by name through bin/../share/cilium/scenes
sed 's/"periods": 3/"periods": 1/' "$prefix/share/cilium/scenes/rig.json" \
  >"$prefix/share/cilium/scenes/installed-only.json"
check "installed cilium runs an installed scene by name (cwd /)" \
  bash -c "cd / && '$prefix/bin/cilium' sim installed-only --out '$work/by-name' -q && test -f '$work/by-name/summary.json'"

# the package
(cd "$build" && cpack -G DEB -B "$work/pkg") >"$work/cpack.log" 2>&1 || {
  echo "FAIL: cpack"
  tail -20 "$work/cpack.log"
  exit 1
}
deb=$(ls "$work"/pkg/cilium_*.deb)
check "the .deb declares its dependencies (libsundials-cvode, libcjson, libplplot, the cairo driver)" \
  bash -c "dpkg-deb -f '$deb' Depends | grep -q libsundials-cvode && dpkg-deb -f '$deb' Depends | grep -q libcjson && dpkg-deb -f '$deb' Depends | grep -q libplplot && dpkg-deb -f '$deb' Depends | grep -q plplot-driver-cairo"
if command -v lintian >/dev/null; then
  check "lintian: no error" lintian --fail-on error "$deb"
else
  echo "FAIL: lintian not installed (tools/setup.sh installs it)"
  fail=1
fi
root=$work/extracted
dpkg-deb -x "$deb" "$root"
check "the extracted cilium --version names SUNDIALS, cJSON, libserialport and PLplot" \
  bash -c "'$root/usr/bin/cilium' --version | grep -q 'SUNDIALS .*cJSON .*libserialport .*PLplot'"
check "the extracted cilium runs the rig scene by name" \
  bash -c "cd / && '$root/usr/bin/cilium' sim rig --set run.periods=1 --out '$work/deb-run' -q && test -f '$work/deb-run/summary.json'"
exit $fail
