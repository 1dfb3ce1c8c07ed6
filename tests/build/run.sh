#!/usr/bin/env bash
# tests/build/run.sh BUILD — the Makefile's detection of the optional front
# ends and its rebuild rules (make test-build, run by make test). Fast and
# offline: fake tools first in PATH stand for a machine in another state.
#   - a fresh machine: `make run` installs (a fake apt-get, which "installs"
#     GLFW), and the viewer is built in that same first run; OpenMPI's runtime
#     is there without its headers (an mpicc, no mpi.h), and rt-mpi is not
#     tried; the meshes cannot be fetched, and the run still renders, exit 0;
#   - `make -n all` without GLFW, with a glfw3.pc whose library does not
#     link, and with an mpicc without mpi.h: exit 0, neither rtview nor
#     rt-mpi; with the real tools (where their Debian packages are installed)
#     both are built;
#   - building rt-mpi leaves everything else up to date (`make -q all`);
#   - a shipped scene run before `make meshes`: the message says to run it.
# A copy of BUILD's objects keeps it fast: only links and the MPI objects
# are made. Ends with "N passed, N failed".
set -uo pipefail
# Our own makes: nothing of the calling make (variables, -n, jobs) leaks in.
unset MAKEFLAGS MFLAGS MAKELEVEL MAKEOVERRIDES
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=$(cd "${1:-build}" && pwd)
passed=0 failed=0
check() { # check NAME COMMAND...: one named pass/fail line
    local name=$1; shift
    if "$@"; then echo "ok   $name"; passed=$((passed + 1)); else echo "FAIL $name"; failed=$((failed + 1)); fi
}
for f in librt.a rt compile-command tools/embed; do
    [ -e "$BUILD/$f" ] || { echo "test-build: $BUILD/$f missing (make all first)"; echo "0 passed, 1 failed"; exit 1; }
done

WORK=$(mktemp -d /tmp/rt-build-test-XXXXXX)
cleanup() { if [ "$failed" = 0 ]; then rm -rf "$WORK"; else echo "test-build: files kept in $WORK"; fi; }
trap cleanup EXIT

# A source tree that shares the sources (symlinks) but not build/, meshes/
# or out.png, with BUILD's core objects copied in.
tree() { # tree DIR: a fresh tree at DIR whose build/ has no rtview, rt-mpi, MPI objects
    mkdir -p "$1/build"
    for f in Makefile src scenes shaders tools scripts tests; do ln -s "$ROOT/$f" "$1/$f"; done
    cp -a "$BUILD/obj" "$BUILD/tools" "$BUILD/librt.a" "$BUILD/rt" "$BUILD/compile-command" "$1/build/"
    rm -rf "$1/build/obj/src/mpi"
}

# Fake tools. pkg-config knows glfw3 only once the fake apt-get has run
# (state file), and then answers as the real one does.
REAL_PKG_CONFIG=$(command -v pkg-config || echo /bin/false)
mkdir -p "$WORK/bin" "$WORK/bin-badglfw" "$WORK/bin-nothing"
cat >"$WORK/bin/apt-get" <<EOF
#!/bin/sh
echo "fake apt-get \$*" >>"$WORK/apt.log"
[ "\$1" = install ] && touch "$WORK/installed"
exit 0
EOF
cat >"$WORK/bin/dpkg-query" <<'EOF'
#!/bin/sh
exit 1
EOF
cat >"$WORK/bin/sudo" <<'EOF'
#!/bin/sh
exec "$@"
EOF
cat >"$WORK/bin/pkg-config" <<EOF
#!/bin/sh
[ -e "$WORK/installed" ] && exec "$REAL_PKG_CONFIG" "\$@"
exit 1
EOF
# OpenMPI's runtime without libopenmpi-dev: mpicc runs, its include and
# library directories do not exist.
cat >"$WORK/bin/mpicc" <<'EOF'
#!/bin/sh
case "$1" in
  -showme:compile) echo "-I/nonexistent/openmpi/include"; exit 0 ;;
  -showme:link) echo "-L/nonexistent/openmpi/lib -lmpi"; exit 0 ;;
esac
exec cc "$@"
EOF
# A glfw3.pc whose library is not there.
cat >"$WORK/bin-badglfw/pkg-config" <<'EOF'
#!/bin/sh
case "$*" in
  *--libs*) echo "-lrt_test_no_such_glfw" ;;
  *--cflags*) echo "-I/nonexistent/glfw/include" ;;
esac
exit 0
EOF
cat >"$WORK/bin-nothing/pkg-config" <<'EOF'
#!/bin/sh
exit 1
EOF
chmod +x "$WORK"/bin*/*

# ---------------------------------------------------------------- a fresh machine
tree "$WORK/fresh"
first_run() {
    (cd "$WORK/fresh" && env -u DISPLAY -u WAYLAND_DISPLAY PATH="$WORK/bin:$PATH" \
        make --no-print-directory run) >"$WORK/fresh.log" 2>&1
}
check "first make run on a fresh machine: exit 0" first_run
check "it installed before building (apt-get install ran)" grep -q '^fake apt-get install' "$WORK/apt.log"
check "its first run built the viewer (GLFW probed after the install)" test -x "$WORK/fresh/build/rtview"
check "mpicc without mpi.h: rt-mpi not tried" \
    bash -c "! grep -q 'rt-mpi\|src/mpi' '$WORK/fresh.log' && [ ! -e '$WORK/fresh/build/rt-mpi' ]"
check "meshes not fetched: a warning, the run goes on" grep -q 'warning: meshes/ not prepared' "$WORK/fresh.log"
check "no display: rendered headless to out.png" \
    bash -c "grep -q 'no display' '$WORK/fresh.log' && [ -s '$WORK/fresh/out.png' ]"

# ---------------------------------------------------------------- make -n all
tree "$WORK/dry"
dry() { # dry FAKEDIR LOG: make -n all with FAKEDIR first in PATH
    (cd "$WORK/dry" && PATH="$1:$PATH" make --no-print-directory -n all) >"$2" 2>&1
}
no_optional() { ! grep -q -- '-o build/rtview\|-o build/rt-mpi\|src/mpi/' "$1"; }
cp "$WORK/bin/mpicc" "$WORK/bin-nothing/" && cp "$WORK/bin/mpicc" "$WORK/bin-badglfw/"
check "no glfw3, mpicc without mpi.h: make -n all succeeds" dry "$WORK/bin-nothing" "$WORK/none.log"
check "... and plans neither rtview nor rt-mpi" no_optional "$WORK/none.log"
check "glfw3.pc whose library does not link: make -n all succeeds" dry "$WORK/bin-badglfw" "$WORK/badglfw.log"
check "... and plans no rtview" no_optional "$WORK/badglfw.log"
installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "ok installed"; }
dry "$WORK/no-such-dir" "$WORK/real.log"
if installed libglfw3-dev && installed libgl-dev; then
    check "real GLFW installed: rtview planned" grep -q -- '-o build/rtview' "$WORK/real.log"
else
    echo "skip real GLFW: libglfw3-dev or libgl-dev not installed"
fi
if installed libopenmpi-dev && command -v mpicc >/dev/null; then
    check "real OpenMPI installed: rt-mpi planned" grep -q -- '-o build/rt-mpi' "$WORK/real.log"
    # ------------------------------------------------------------ rebuilds
    # make (all but rt-mpi); make test-mpi's build; make -q: nothing to do.
    check "build rtview, then rt-mpi (its objects compiled)" \
        bash -c "cd '$WORK/dry' && make --no-print-directory build/rt build/rtview >'$WORK/mpi.log' 2>&1 &&
                 make --no-print-directory build/rt-mpi >>'$WORK/mpi.log' 2>&1 && grep -q -- '-c src/mpi/' '$WORK/mpi.log'"
    check "... then everything else is still up to date (make -q all)" \
        bash -c "cd '$WORK/dry' && make -q all"
else
    echo "skip real OpenMPI: libopenmpi-dev not installed"
fi

# ---------------------------------------------------------------- meshes/ not made
# A shipped scene whose meshes/ is missing: exit 2 and the line says what to run.
mkdir -p "$WORK/nomeshes/scenes" && cp "$ROOT/scenes/bunny.json" "$WORK/nomeshes/scenes/"
(cd "$WORK/nomeshes" && "$BUILD/rt" render scenes/bunny.json -q -o out.png) 2>"$WORK/nomeshes.err"
check "scenes/bunny.json without meshes/: exit 2" test $? = 2
check "... one line that says to run make meshes" \
    bash -c "[ \$(wc -l <'$WORK/nomeshes.err') = 1 ] && grep -q '^rt: scenes/bunny.json: .*meshes/.*(run make meshes' '$WORK/nomeshes.err'"

echo "test-build: $passed passed, $failed failed"
[ "$failed" = 0 ]
