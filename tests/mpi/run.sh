#!/usr/bin/env bash
# run.sh BUILD — rt-mpi's tests (make test-mpi), on this machine over
# loopback with 1, 2 and 4 ranks:
#   - 1, 2 and 4 ranks give the same image bit for bit, for any chunk size;
#     rt (one process, sequential double sums) agrees within 1e-6 relative;
#   - a --time budget's image is the --spp image of the samples it reports;
#   - bad input on one rank or on all: one clear line, status 2, no hang;
#   - a rank stopped (SIGSTOP) or killed (SIGKILL) mid-render: the job ends
#     with an error instead of hanging;
#   - SIGINT on any rank (or SIGTERM, what mpirun sends every rank on
#     Ctrl-C): the chunks in flight finish and rank 0 writes the image they
#     make, status 128 + the signal; a second one aborts, writing nothing;
#   - -o naming the scene (through a link) is refused, the scene untouched.
# Every mpirun is bounded by `timeout`; status 124 means a hang.
set -uo pipefail
cd "$(dirname "$0")/../.."
BUILD=${1:-build}
RT_MPI=$BUILD/rt-mpi
RT=$BUILD/rt
if ! command -v mpirun >/dev/null || [ ! -x "$RT_MPI" ]; then
    echo "test-mpi: no mpirun or no $RT_MPI: skipped"
    exit 0
fi
if [ "$(id -u)" = 0 ]; then
    export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
# Containers often forbid the cross-process memory copy OpenMPI uses for
# large shared-memory messages; plain copies work everywhere.
export OMPI_MCA_btl_vader_single_copy_mechanism=none

work=$(mktemp -d /tmp/rt-mpi-test-XXXXXX)
# The rank this script stopped, if mpirun left it behind (only while it is
# still our rt-mpi: a pid can be reused).
reap_signalled_rank() {
    local pid
    pid=$(cat "$work/pid" 2>/dev/null) || return 0
    if [ -n "$pid" ] && grep -q rt-mpi "/proc/$pid/cmdline" 2>/dev/null; then
        kill -KILL "$pid" 2>/dev/null
    fi
    rm -f "$work/pid"
}
cleanup() {
    reap_signalled_rank
    rm -rf "$work"
}
trap cleanup EXIT

SCENE=scenes/cornell.json
BAD=tests/scenes/bad/truncated.json
SIZE=(--width 40 --height 32)
HEADER=$(printf 'PF\n40 32\n-1.0\n' | wc -c)
failures=0
pass() { echo "ok   $1"; }
fail() { echo "FAIL $1"; failures=$((failures + 1)); }

mpi() { # mpi NP ARGS... : a bounded mpirun of rt-mpi, stderr to $work/err
    local np=$1; shift
    timeout 60 mpirun --oversubscribe -np "$np" "$RT_MPI" "$@" 2>"$work/err"
}

# Largest relative difference between two 40×32 PFMs.
max_relative() {
    paste <(tail -c +$((HEADER + 1)) "$1" | od -An -v -f -w4) \
          <(tail -c +$((HEADER + 1)) "$2" | od -An -v -f -w4) |
        awk '{ d = $1 - $2; if (d < 0) d = -d; m = ($1 > $2 ? $1 : $2);
               if (m > 0 && d / m > r) r = d / m } END { printf "%.3g\n", r + 0 }'
}

# Lines rt-mpi itself printed (mpirun adds its own banners).
our_lines() { grep -c '^rt-mpi: ' "$work/err"; }

# ---------------------------------------------------------------- same image
for np in 1 2 4; do
    if mpi "$np" render "$SCENE" "${SIZE[@]}" --spp 24 --chunk 1 --stats -o "$work/np$np.pfm"; then
        pass "render with $np ranks"
    else
        fail "render with $np ranks: status $? ($(head -c 300 "$work/err"))"
    fi
done
# The 24 chunks really were shared (each rank asks for 2 at once).
working=$(grep -c '^stats: rank [0-9]* .*: [1-9][0-9]* chunks' "$work/err")
if [ "$working" -ge 2 ]; then
    pass "4 ranks: $working of them rendered chunks"
else
    fail "4 ranks: only $working rendered chunks: $(cat "$work/err")"
fi
for np in 2 4; do
    if cmp -s "$work/np1.pfm" "$work/np$np.pfm"; then
        pass "$np ranks give the 1-rank image bit for bit"
    else
        fail "$np ranks differ from 1 rank"
    fi
done
mpi 4 render "$SCENE" "${SIZE[@]}" --spp 24 --chunk 5 -q -o "$work/k5_np4.pfm"
mpi 1 render "$SCENE" "${SIZE[@]}" --spp 24 --chunk 5 -q -o "$work/k5_np1.pfm"
if cmp -s "$work/k5_np1.pfm" "$work/k5_np4.pfm"; then
    pass "chunks of 5 (the last one short): 4 ranks give the 1-rank image"
else
    fail "chunks of 5: 4 ranks differ from 1 rank"
fi

# rt sums each pixel's samples in sample order in double; rt-mpi sums them
# exactly. Both round to float: at most an ulp or so apart (1.2e-7), while
# one sample fewer changes pixels by percents.
"$RT" render "$SCENE" "${SIZE[@]}" --spp 24 -q -o "$work/rt24.pfm"
"$RT" render "$SCENE" "${SIZE[@]}" --spp 23 -q -o "$work/rt23.pfm"
same=$(max_relative "$work/rt24.pfm" "$work/np1.pfm")
other=$(max_relative "$work/rt23.pfm" "$work/np1.pfm")
if awk -v a="$same" -v b="$other" 'BEGIN { exit !(a <= 1e-6 && b > 1e-3) }'; then
    pass "rt --spp 24 agrees with rt-mpi within 1e-6 ($same); --spp 23 does not ($other)"
else
    fail "rt vs rt-mpi: max relative difference $same (want <= 1e-6), 23 spp: $other"
fi

if mpi 2 render "$SCENE" "${SIZE[@]}" --spp 4 -q -o "$work/frame.exr" &&
    [ "$(od -An -tx1 -N4 "$work/frame.exr" | tr -d ' ')" = "762f3101" ] &&
    [ -z "$(ls "$work" | grep tmp-)" ]; then
    pass "EXR output from 2 ranks, no temporary left"
else
    fail "EXR output"
fi

# ---------------------------------------------------------------- feature buffers
# --aov: each buffer reduced exactly like the colour, so 1 and 3 ranks give
# the same files bit for bit, and rt's within float rounding (1e-6).
aovs_same=true
mpi 1 render "$SCENE" "${SIZE[@]}" --spp 8 --chunk 1 --aov albedo,normal,depth,halves -q -o "$work/aov1.pfm" || aovs_same=false
mpi 3 render "$SCENE" "${SIZE[@]}" --spp 8 --chunk 3 --aov albedo,normal,depth,halves -q -o "$work/aov3.pfm" || aovs_same=false
"$RT" render "$SCENE" "${SIZE[@]}" --spp 8 --aov albedo,normal,depth,halves -q -o "$work/aovrt.pfm" || aovs_same=false
worst=0
for name in albedo normal depth even odd; do
    cmp -s "$work/aov1.$name.pfm" "$work/aov3.$name.pfm" || aovs_same=false
    d=$(max_relative "$work/aov1.$name.pfm" "$work/aovrt.$name.pfm")
    worst=$(awk -v a="$d" -v b="$worst" 'BEGIN { print (a > b ? a : b) }')
done
if $aovs_same && awk -v a="$worst" 'BEGIN { exit !(a <= 1e-6) }'; then
    pass "--aov: 1 and 3 ranks give the same buffers, rt's within $worst"
else
    fail "--aov: buffers differ between ranks or from rt ($worst)"
fi

# ---------------------------------------------------------------- denoising
# --denoise: rank 0 denoises the reduced buffers; 1 and 3 ranks write the same
# bytes, within float rounding of rt render --denoise, and with --aov the raw
# image beside it (NAME.raw.pfm) is the image without --denoise.
dn_same=true
mpi 1 render "$SCENE" "${SIZE[@]}" --spp 8 --chunk 1 --denoise -q -o "$work/dn1.pfm" || dn_same=false
mpi 3 render "$SCENE" "${SIZE[@]}" --spp 8 --chunk 3 --denoise --aov albedo -q -o "$work/dn3.pfm" || dn_same=false
mpi 1 render "$SCENE" "${SIZE[@]}" --spp 8 --chunk 1 -q -o "$work/raw1.pfm" || dn_same=false
"$RT" render "$SCENE" "${SIZE[@]}" --spp 8 --denoise -q -o "$work/dnrt.pfm" || dn_same=false
cmp -s "$work/dn1.pfm" "$work/dn3.pfm" || dn_same=false
cmp -s "$work/raw1.pfm" "$work/dn3.raw.pfm" || dn_same=false
d=$(max_relative "$work/dn1.pfm" "$work/dnrt.pfm")
if $dn_same && awk -v a="$d" 'BEGIN { exit !(a <= 1e-5) }'; then
    pass "--denoise: 1 and 3 ranks write the same image, rt's within $d, the raw one beside"
else
    fail "--denoise: images differ between ranks, from rt ($d) or the raw one is wrong"
fi

# ---------------------------------------------------------------- time budget
mpi 2 render "$SCENE" "${SIZE[@]}" --time 0.5s --stats -o "$work/budget.pfm"
spp=$(sed -n 's/^stats: [^,]*, \([0-9]*\) spp.*/\1/p' "$work/err")
if [ -n "$spp" ] && [ "$spp" -gt 0 ] &&
    mpi 1 render "$SCENE" "${SIZE[@]}" --spp "$spp" -q -o "$work/budget_ref.pfm" &&
    cmp -s "$work/budget.pfm" "$work/budget_ref.pfm"; then
    pass "--time 0.5s on 2 ranks: $spp spp, the same image as --spp $spp"
else
    fail "--time budget: spp '$spp', or its image differs from --spp"
fi

# ---------------------------------------------------------------- bad input
expect_bad_input() { # expect_bad_input STATUS WHAT PATTERN
    if [ "$1" = 2 ] && [ "$(our_lines)" = 1 ] && grep -q -- "$3" "$work/err"; then
        pass "$2: status 2, one line: $(grep '^rt-mpi: ' "$work/err" | head -c 160)"
    else
        fail "$2: status $1, $(our_lines) lines: $(head -c 300 "$work/err")"
    fi
}
timeout 60 mpirun --oversubscribe -np 1 "$RT_MPI" render "$SCENE" "${SIZE[@]}" -o "$work/b.pfm" \
    : -np 1 "$RT_MPI" render "$BAD" "${SIZE[@]}" -o "$work/b.pfm" 2>"$work/err"
expect_bad_input $? "a corrupt scene on rank 1 only" "^rt-mpi: rank 1 .*truncated.json"
timeout 60 mpirun --oversubscribe -np 1 "$RT_MPI" render "$BAD" "${SIZE[@]}" -o "$work/b.pfm" \
    : -np 2 "$RT_MPI" render "$SCENE" "${SIZE[@]}" -o "$work/b.pfm" 2>"$work/err"
expect_bad_input $? "a corrupt scene on rank 0 only" "^rt-mpi: $BAD"
mpi 3 render "$BAD" -o "$work/b.pfm"
expect_bad_input $? "a corrupt scene on every rank" "^rt-mpi: $BAD"
mpi 2 render "$SCENE" --spp 0
expect_bad_input $? "a bad option" "^rt-mpi: --spp 0: expected"
mpi 2 render "$SCENE" -o "$work/no/such/dir/x.exr"
expect_bad_input $? "an output directory that does not exist" "x.exr: cannot create a file here"
if [ -e "$work/b.pfm" ]; then fail "a failed job wrote an image"; fi
if mpi 2 render --help >"$work/out" && [ "$(grep -c '^usage: ' "$work/out")" = 1 ]; then
    pass "--help: printed once, status 0"
else
    fail "--help"
fi

# ---------------------------------------------------------------- dead ranks
# Rank 1 runs under a shell that records its pid, then is stopped or killed
# mid-render. A stopped rank can only be noticed by its silence (--timeout).
signal_rank_1() { # signal_rank_1 SIGNAL: prints mpirun's status
    rm -f "$work/pid"
    local args=(render "$SCENE" "${SIZE[@]}" --spp 100000 --timeout 2s -q -o "$work/d.pfm")
    timeout 60 mpirun --oversubscribe -np 1 "$RT_MPI" "${args[@]}" \
        : -np 1 sh -c 'echo $$ > "$0"; exec "$@"' "$work/pid" "$RT_MPI" "${args[@]}" \
        2>"$work/err" &
    local job=$!
    for _ in $(seq 100); do [ -s "$work/pid" ] && break; sleep 0.1; done
    sleep 2
    kill "-$1" "$(cat "$work/pid")"
    wait "$job"
    local status=$?
    reap_signalled_rank
    echo "$status"
}
status=$(signal_rank_1 STOP)
if [ "$status" != 0 ] && [ "$status" != 124 ] && grep -q "rank 1 .*has sent nothing" "$work/err"; then
    pass "a stopped rank: the job ends (status $status): $(grep '^rt-mpi: ' "$work/err" | head -c 120)"
else
    fail "a stopped rank: status $status: $(head -c 300 "$work/err")"
fi
status=$(signal_rank_1 KILL)
if [ "$status" != 0 ] && [ "$status" != 124 ]; then
    pass "a killed rank: the job ends (status $status)"
else
    fail "a killed rank: status $status: $(head -c 300 "$work/err")"
fi
if [ -e "$work/d.pfm" ]; then fail "a failed job wrote an image"; fi

# ---------------------------------------------------------------- interruptions
# rank 1 runs under a shell that records its pid (as above); it gets SIGINT
# once its signal watch runs, i.e. once the job renders (an ASSIGN came).
# With two signals, chunks of 64 spp on a larger image take long enough
# that the second comes while the first chunk still renders.
interrupt_rank_1() { # interrupt_rank_1 COUNT SIGNAL: prints mpirun's status
    rm -f "$work/pid" "$work/i.pfm"
    local args=(render "$SCENE" "${SIZE[@]}" --spp 1000000 -o "$work/i.pfm")
    if [ "$1" = 2 ]; then args+=(--width 200 --height 200 --chunk 64); fi
    timeout 60 mpirun --oversubscribe -np 1 "$RT_MPI" "${args[@]}" \
        : -np 1 sh -c 'echo $$ > "$0"; exec "$@"' "$work/pid" "$RT_MPI" "${args[@]}" \
        2>"$work/err" &
    local job=$!
    for _ in $(seq 100); do [ -s "$work/pid" ] && break; sleep 0.1; done
    local pid
    pid=$(cat "$work/pid")
    for _ in $(seq 300); do
        [ "$(ls "/proc/$pid/task" 2>/dev/null | wc -l)" -ge 3 ] && break; sleep 0.1
    done
    sleep 1
    kill "-$2" "$pid"
    if [ "$1" = 2 ]; then
        # Signals do not queue: two that come before the rank's watch thread
        # (sigwait) runs are one. So the second is sent again until the rank
        # is gone (a third counts as a second: it aborts too).
        for _ in $(seq 20); do
            sleep 0.3
            grep -q rt-mpi "/proc/$pid/cmdline" 2>/dev/null || break # gone, or a zombie
            kill "-$2" "$pid" 2>/dev/null || break
        done
    fi
    wait "$job"
    local status=$?
    reap_signalled_rank
    echo "$status"
}
status=$(interrupt_rank_1 1 INT)
held=$(sed -n 's/^rt-mpi: SIGINT on rank 1 .*: .* holds the image rendered so far, \([0-9]*\) samples per pixel.*/\1/p' "$work/err")
if [ "$status" = 130 ] && [ -n "$held" ] && [ "$held" -gt 0 ] &&
    [ "$(head -c "$HEADER" "$work/i.pfm" | od -An -c | tr -d ' \n')" = 'PF\n4032\n-1.0\n' ] &&
    [ "$(wc -c <"$work/i.pfm")" = $((HEADER + 40 * 32 * 12)) ] &&
    [ -z "$(ls "$work" | grep tmp-)" ]; then
    pass "SIGINT on rank 1: status 130, the image of $held spp written whole"
else
    fail "SIGINT on rank 1: status $status, spp '$held': $(head -c 400 "$work/err")"
fi
if [ -n "$held" ] && mpi 1 render "$SCENE" "${SIZE[@]}" --spp "$held" -q -o "$work/i_ref.pfm" &&
    cmp -s "$work/i.pfm" "$work/i_ref.pfm"; then
    pass "the interrupted image is the --spp $held image, bit for bit"
else
    fail "the interrupted image differs from --spp '$held'"
fi
status=$(interrupt_rank_1 2 INT)
if [ "$status" != 0 ] && [ "$status" != 124 ] && [ ! -e "$work/i.pfm" ] &&
    [ -z "$(ls "$work" | grep tmp-)" ] && grep -q "SIGINT again: aborted" "$work/err"; then
    pass "two SIGINTs on rank 1: aborted (status $status), nothing written"
else
    fail "two SIGINTs: status $status, $(ls "$work"): $(head -c 300 "$work/err")"
fi
# Ctrl-C on mpirun: OpenMPI sends every rank SIGTERM (then SIGKILL after a
# grace period); the ranks finish their chunks and rank 0 writes in time.
rm -f "$work/i.pfm"
timeout 60 mpirun --oversubscribe -np 2 "$RT_MPI" render "$SCENE" "${SIZE[@]}" --spp 1000000 \
    -o "$work/i.pfm" 2>"$work/err" &
job=$!
# rt-mpi blocks SIGTERM from its first instruction on, but a signal that
# comes while MPI starts the job ends it with nothing written. Wait until
# both ranks run their own threads (a loaded host can take seconds to start
# them), then three seconds more, as a user who presses Ctrl-C on a render.
for _ in $(seq 300); do
    ready=0
    for pid in $(pgrep -x rt-mpi); do
        [ "$(ls "/proc/$pid/task" 2>/dev/null | wc -l)" -ge 3 ] && ready=$((ready + 1))
    done
    [ "$ready" -ge 2 ] && break
    sleep 0.1
done
sleep 3
# To mpirun itself, as a terminal's Ctrl-C would: `timeout` passes a signal it
# gets on to its child and then to its whole process group, so mpirun would
# see two SIGINTs, and OpenMPI takes a second one as "kill now" (this test
# failed one run in three that way).
kill -INT "$(pgrep -P "$job" -x mpirun)"
wait "$job"
status=$?
if [ -s "$work/i.pfm" ] && grep -q "^rt-mpi: SIGTERM on rank .* holds the image rendered so far" "$work/err" &&
    [ -z "$(ls "$work" | grep tmp-)" ]; then
    pass "SIGINT on mpirun: every rank got SIGTERM, the image was written (mpirun status $status)"
else
    fail "SIGINT on mpirun: status $status: $(head -c 300 "$work/err")"
fi
cp "$SCENE" "$work/scene.json"
ln -sf scene.json "$work/scene.pfm"
mpi 2 render "$work/scene.json" -o "$work/scene.pfm"
expect_bad_input $? "-o that is the scene (a symbolic link)" "is the input file"
if cmp -s "$SCENE" "$work/scene.json"; then
    pass "the scene is untouched"
else
    fail "the scene was changed"
fi

if [ "$failures" -gt 0 ]; then
    echo "test-mpi: $failures failed"
    exit 1
fi
echo "test-mpi: all passed"
