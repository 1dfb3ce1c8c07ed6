#!/usr/bin/env bash
# tests/build/fresh-debian.sh [REPO] — the README's first steps on a really
# fresh machine (make test-fresh): a minimal Debian 12 made with mmdebstrap
# (minbase + git, ca-certificates, make), the repository's HEAD cloned into
# it, then, in a chroot, as a new user would:
#   1. make run, no display: renders headless, exit 0, and the viewer was
#      built in that first run;
#   2. OpenMPI's runtime without its headers (openmpi-bin alone): make run
#      still exits 0 and does not try rt-mpi;
#   3. Xvfb installed and started (xvfb-run): make run opens the window,
#      xdotool finds it and presses Esc, exit 0;
#   4. make test, exit 0.
# Needs root and the network (Debian's mirror): minutes, so it is not part of
# make test; tests/build/run.sh checks the same detection offline. Mounts
# /proc, /sys and /dev into the chroot and always unmounts them (trap), and
# removes the chroot only when no mount is left under it. Logs are copied
# to KEEP=DIR if given; COMMIT=REV tries another commit of REPO,
# SKIP_TEST=1 stops before make test. Ends with "N passed, N failed".
# The chroot's makes get MAKEFLAGS=$FRESH_MAKEFLAGS (default -j2; empty: one job).
set -uo pipefail
[ "$(id -u)" = 0 ] || { echo "fresh-debian: needs root (mmdebstrap, chroot, mount)"; exit 2; }
REPO=$(cd "${1:-$(dirname "$0")/../..}" && pwd)
COMMIT=$(git -C "$REPO" rev-parse "${COMMIT:-HEAD}") || exit 2
MIRROR=${MIRROR:-http://deb.debian.org/debian}
JOBS=${FRESH_MAKEFLAGS--j2}
if ! command -v mmdebstrap >/dev/null; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq mmdebstrap || exit 2
fi

WORK=$(mktemp -d /tmp/rt-fresh-XXXXXX)
ROOTFS=$WORK/rootfs LOGS=$WORK/logs
mkdir -p "$ROOTFS" "$LOGS"
passed=0 failed=0
mounts_under() { awk -v r="$ROOTFS" '$2 == r || index($2, r "/") == 1 { print $2 }' /proc/self/mounts; }
# Processes still running inside the chroot (ours: Xvfb ending, a daemon).
chroot_pids() {
    local p
    for p in /proc/[0-9]*; do
        [ "$(readlink "$p/root" 2>/dev/null)" = "$ROOTFS" ] && echo "${p#/proc/}"
    done
}
cleanup() {
    local m pids try
    pids=$(chroot_pids)
    if [ -n "$pids" ]; then
        kill $pids 2>/dev/null; sleep 2
        pids=$(chroot_pids); [ -n "$pids" ] && kill -KILL $pids 2>/dev/null && sleep 1
    fi
    for m in dev sys proc; do
        for try in 1 2 3 4 5; do
            mountpoint -q "$ROOTFS/$m" || break
            umount -R "$ROOTFS/$m" 2>/dev/null || sleep 1
        done
        # Still busy: detached now, freed when its last user ends.
        mountpoint -q "$ROOTFS/$m" && umount -R -l "$ROOTFS/$m"
    done
    if [ -n "$(mounts_under)" ]; then
        echo "fresh-debian: mounts left under $ROOTFS, not removing it:"; mounts_under
        exit 1
    fi
    if [ -n "${KEEP:-}" ]; then
        mkdir -p "$KEEP" && cp -a "$LOGS" "$KEEP/" && echo "fresh-debian: logs in $KEEP/logs"
    fi
    rm -rf --one-file-system "$WORK"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

check() { # check NAME COMMAND...: one named pass/fail line
    local name=$1; shift
    if "$@"; then echo "ok   $name"; passed=$((passed + 1)); else echo "FAIL $name"; failed=$((failed + 1)); fi
}
# step NAME COMMAND: runs COMMAND in the chroot's clone, logged and timed;
# sets $status and $seconds.
step() {
    local name=$1 start; shift
    start=$(date +%s)
    chroot "$ROOTFS" /usr/bin/env -i HOME=/root LANG=C.UTF-8 TERM=dumb MAKEFLAGS="$JOBS" \
        PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
        /bin/bash -c "cd /root/rt && $*" >"$LOGS/$name.log" 2>&1 </dev/null
    status=$?
    seconds=$(($(date +%s) - start))
    echo "step $name: exit $status in ${seconds} s ($*)"
}

start=$(date +%s)
echo "fresh-debian: mmdebstrap bookworm into $ROOTFS (commit $COMMIT)"
mmdebstrap --variant=minbase --include=git,ca-certificates,make bookworm "$ROOTFS" \
    "deb $MIRROR bookworm main" "deb $MIRROR bookworm-updates main" \
    "deb ${MIRROR%/debian}/debian-security bookworm-security main" \
    >"$LOGS/mmdebstrap.log" 2>&1 </dev/null
status=$?
echo "step mmdebstrap: exit $status in $(($(date +%s) - start)) s"
[ "$status" = 0 ] || { tail -20 "$LOGS/mmdebstrap.log"; echo "0 passed, 1 failed"; exit 1; }
[ -e /etc/resolv.conf ] && cp -L /etc/resolv.conf "$ROOTFS/etc/resolv.conf.host" &&
    mv "$ROOTFS/etc/resolv.conf.host" "$ROOTFS/etc/resolv.conf"

mount -t proc proc "$ROOTFS/proc" &&
    mount --rbind /sys "$ROOTFS/sys" && mount --make-rslave "$ROOTFS/sys" &&
    mount --rbind /dev "$ROOTFS/dev" && mount --make-rslave "$ROOTFS/dev" ||
    { echo "fresh-debian: cannot mount /proc, /sys, /dev"; exit 1; }

git clone -q --no-checkout "$REPO" "$ROOTFS/root/rt" && git -C "$ROOTFS/root/rt" checkout -q "$COMMIT" ||
    { echo "fresh-debian: cannot clone $REPO"; exit 1; }
R=$ROOTFS/root/rt

# ---------------------------------------------------------------- 1. headless
step run-headless make run
check "1. make run without a display: exit 0" test "$status" = 0
check "1. it rendered headless to out.png" bash -c "grep -q 'no display' '$LOGS/run-headless.log' && [ -s '$R/out.png' ]"
check "1. its first run built the viewer" test -x "$R/build/rtview"
check "1. the shipped scenes' meshes are there" \
    bash -c "[ -s '$R/meshes/bunny.obj' ] && [ -s '$R/meshes/checker.png' ] && [ -s '$R/meshes/million.ply' ]"
step bunny build/rt render scenes/bunny.json --spp 1 --width 64 --height 48 -q -o bunny.png
check "1. scenes/bunny.json renders right after make run" test "$status" = 0

# ---------------------------------------------------------------- 2. MPI runtime, no headers
step mpi-runtime "apt-get install -y -qq --no-install-recommends openmpi-bin >/dev/null && command -v mpicc && make run"
check "2. openmpi-bin without libopenmpi-dev: make run exit 0" test "$status" = 0
check "2. ... and rt-mpi was not tried" \
    bash -c "! grep -q 'src/mpi/' '$LOGS/mpi-runtime.log' && [ ! -e '$R/build/rt-mpi' ]"

# ---------------------------------------------------------------- 3. a display
# xdotool waits for the window titled rtview, then presses Esc in it, as a
# user closing it would: the window is shown and takes keys.
cat >"$ROOTFS/root/close-window.sh" <<'EOF2'
#!/bin/sh
w=$(timeout 300 xdotool search --sync --name '^rtview' | head -n 1)
[ -n "$w" ] || { echo "close-window: no rtview window"; exit 1; }
echo "close-window: rtview window $w: $(xdotool getwindowname "$w")"
sleep 2
xdotool windowfocus --sync "$w" key Escape
EOF2
chmod +x "$ROOTFS/root/close-window.sh"
step window "apt-get install -y -qq xvfb xauth xdotool >/dev/null && LIBGL_ALWAYS_SOFTWARE=1 \
    xvfb-run -a -s '-screen 0 800x600x24' sh -c '/root/close-window.sh & timeout 600 make run; s=\$?; wait; exit \$s'"
check "3. make run under Xvfb: exit 0" test "$status" = 0
check "3. ... it opened the viewer's window" grep -q '^rtview: .*framebuffer [0-9]*×[0-9]*' "$LOGS/window.log"
check "3. ... which xdotool found and closed with Esc" grep -q '^close-window: rtview window [0-9]' "$LOGS/window.log"

# ---------------------------------------------------------------- 4. the tests
if [ -z "${SKIP_TEST:-}" ]; then
    step test make test
    check "4. make test: exit 0" test "$status" = 0
    grep -E '(Synthesis|test-[a-z]*:|window test:)' "$LOGS/test.log" | sed 's/^/     /'
fi

if [ "$failed" != 0 ]; then
    for f in "$LOGS"/*.log; do echo "---- $(basename "$f") (last 15 lines)"; tail -15 "$f"; done
fi
echo "fresh-debian: $passed passed, $failed failed, $(($(date +%s) - start)) s in all"
[ "$failed" = 0 ]
