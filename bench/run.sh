#!/bin/bash
# run.sh BUILD_DIR — `make bench` (bench/README.md says what each part means):
#   speed      lecture 1 frame times through the core API (bench_speed), and
#              POV-Ray 3.7 on the same scene (bench/lecture1.pov), with rt/POV;
#   callgrind  instruction counts of the 512×512 lecture-1 frame, 1 thread;
#   error      relMSE against time for the stochastic scenes (bench_error),
#              CSV and PNG plots in bench/out/, equal-time ratios (the denoised
#              curve among them);
#   denoise    the denoiser's speed at 512×512 (bench_denoise), and raw against
#              denoised error up to DENOISE_MAX_SPP (256) on smallpt, cornell
#              and bunny, in bench/out/denoise/;
#   estimate   the error estimate against the true relMSE (bench_estimate, the
#              render's own even/odd halves) up to ESTIMATE_MAX_SPP (256) on
#              cornell, smallpt, bunny and materials at reduced sizes, against
#              the NAME_small references (4096 spp, materials 8192, or
#              ESTIMATE_REF_SPP; rendered here when missing or stale),
#              materials at 660×560, and sky, panel and lights against the
#              error part's references, in bench/out/estimate/.
#   split      (only when named) the denoised image's error measured on an
#              independent render (bench_split) on the estimate part's scenes
#              up to SPLIT_MAX_SPP (1024; materials 660×560 to 256), in
#              bench/out/split/.
# BENCH_ONLY=speed,callgrind,error,denoise,estimate[,split] picks parts; REPS, POV_REPS set
# repetitions.
# Everything printed is also in bench/out/bench.log.
set -euo pipefail
BUILD=${1:-build}
cd "$(dirname "$0")/.."
OUT=bench/out
mkdir -p "$OUT"
REPS=${REPS:-9}
POV_REPS=${POV_REPS:-5}
ONLY=${BENCH_ONLY:-speed,callgrind,error,denoise,estimate}
SIZE=1024
CORES=$(nproc)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
exec > >(tee "$OUT/bench.log") 2>&1

part() { [[ ",$ONLY," == *",$1,"* ]]; }

# ensure_ref NAME SCENE SIZE SPP: bench/refs/NAME.pfm rendered (bench_error
# --make-ref) unless it is there for this scene file, size and sample count.
ensure_ref() {
    local want
    want="scene $2 sha256 $(sha256sum "$2" | cut -d' ' -f1) size $3 spp $4"
    if [ ! -f "bench/refs/$1.pfm" ] || [ "$(cat "bench/refs/$1.meta" 2>/dev/null)" != "$want" ]; then
        echo
        echo "== reference $1 missing or stale: rendering it ($4 spp; minutes)"
        "$BUILD/bench/bench_error" "$2" --make-ref "bench/refs/$1.pfm" --size "$3" --spp "$4" \
            | tee "bench/refs/$1.log"
        echo "$want" > "bench/refs/$1.meta"
    fi
}

echo "== machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1)"
echo "   $(date -u '+%Y-%m-%d %H:%M UTC'), rt $(git rev-parse --short HEAD 2>/dev/null || echo '?')" \
     "(plus uncommitted changes if any), load average $(cut -d' ' -f1-3 /proc/loadavg)"

# lecture1.json with shadows on: the scene file is the lecture's, shadows off.
SHADOW_SCENE="$TMP/lecture1_shadows.json"
sed 's/"shadows": false/"shadows": true/' scenes/lecture1.json > "$SHADOW_SCENE"
grep -q '"shadows": true' "$SHADOW_SCENE" || { echo "run.sh: could not turn shadows on in scenes/lecture1.json"; exit 1; }

# ---------------------------------------------------------------- speed
# POV's own trace time of one render (it excludes parsing), in ms, and its
# ray count (camera rays + shadow ray tests).
pov_once() { # shadows threads size output
    local out=$4 log="$TMP/pov.log"
    HOME="$TMP" povray +Ibench/lecture1.pov "$out" +W"$3" +H"$3" -A +WT"$2" -D -V \
        Declare=SHADOWS="$1" > "$log" 2>&1 || { cat "$log"; return 1; }
    local seconds rays shadow_rays
    seconds=$(sed -n 's/.*Trace Time:.*(\([0-9.]*\) seconds).*/\1/p' "$log")
    rays=$(sed -n 's/^Rays: *\([0-9]*\).*/\1/p' "$log")
    shadow_rays=$(sed -n 's/^Shadow Ray Tests: *\([0-9]*\).*/\1/p' "$log")
    [ -n "$seconds" ] || { echo "run.sh: no Trace Time in POV-Ray's output:"; cat "$log"; return 1; }
    echo "$(awk -v s="$seconds" 'BEGIN { printf "%.2f", s * 1000 }') $((rays + ${shadow_rays:-0}))"
}

pov_best() { # shadows threads size: "best_ms median_ms rays" over POV_REPS runs
    local times=() line rays
    for _ in $(seq "$POV_REPS"); do
        line=$(pov_once "$1" "$2" "$3" -F)
        times+=("${line% *}")
        rays=${line#* }
    done
    printf '%s\n' "${times[@]}" | sort -g | awk -v r="$rays" \
        '{ t[NR] = $1 } END { m = NR % 2 ? t[(NR + 1) / 2] : (t[NR / 2] + t[NR / 2 + 1]) / 2;
           printf "%s %.2f %s\n", t[1], m, r }'
}

if part speed; then
    echo
    echo "== speed: rt (bench_speed, core API)"
    "$BUILD/bench/bench_speed" scenes/lecture1.json --size "$SIZE" --reps "$REPS" \
        --csv "$OUT/speed_rt.csv"
    echo
    echo "== speed: POV-Ray $(povray --version 2>&1 | sed -n 's/^POV-Ray \([^ ]*\).*/\1/p' | head -1)," \
         "bench/lecture1.pov, ${SIZE}×${SIZE}, no antialiasing, POV's trace time, best of $POV_REPS"
    printf '%-8s %7s %12s %10s %10s %9s | %10s %8s\n' shadows threads "POV rays" "best ms" \
        "median ms" "ns/ray" "rt best ms" "rt/POV"
    for shadows in 0 1; do
        for threads in 1 "$CORES"; do
            read -r best median rays < <(pov_best "$shadows" "$threads" "$SIZE")
            rt_best=$(awk -F, -v s="$shadows" -v t="$threads" -v n="$SIZE" \
                '$1 == n && $2 == s && $3 == t { print $5; exit }' "$OUT/speed_rt.csv")
            awk -v sh="$shadows" -v th="$threads" -v b="$best" -v m="$median" -v r="$rays" \
                -v rt="$rt_best" 'BEGIN { printf "%-8s %7d %12d %10.2f %10.2f %9.2f | %10.2f %8.3f\n",
                sh ? "on" : "off", th, r, b, m, b * 1e6 / r, rt, rt / b }'
        done
    done
    echo "(rt/POV < 1: rt is faster. POV's ray count includes its shadow ray tests.)"
    # One image of each for an eye check: same picture, same tones.
    pov_once 0 "$CORES" 512 +O"$OUT/pov_lecture1.png" > /dev/null
    pov_once 1 "$CORES" 512 +O"$OUT/pov_lecture1_shadows.png" > /dev/null
    "$BUILD/rt" render scenes/lecture1.json -q -o "$OUT/rt_lecture1.png"
    "$BUILD/rt" render "$SHADOW_SCENE" -q -o "$OUT/rt_lecture1_shadows.png"
    echo "images to compare: $OUT/{rt,pov}_lecture1{,_shadows}.png"
fi

# ---------------------------------------------------------------- callgrind
# Instruction counts do not depend on the load: the stable speed figure.
if part callgrind; then
    echo
    echo "== callgrind: 512×512 lecture 1 frame, build/rt render --threads 1"
    printf '%-8s %14s %16s %12s %10s\n' shadows "Ir (process)" "Ir (render only)" rays "Ir/ray"
    for shadows in off on; do
        scene=scenes/lecture1.json
        [ "$shadows" = on ] && scene=$SHADOW_SCENE
        cmd=("$BUILD/rt" render "$scene" --threads 1 --stats -o "$TMP/cg.pfm")
        valgrind --tool=callgrind --callgrind-out-file="$TMP/cg.all" "${cmd[@]}" > "$TMP/cg.log" 2>&1
        total=$(sed -n 's/.*Collected : *\([0-9]*\).*/\1/p' "$TMP/cg.log")
        valgrind --tool=callgrind --callgrind-out-file="$OUT/callgrind.lecture1_$shadows.out" \
            --toggle-collect=rt_renderer_render "${cmd[@]}" > "$TMP/cg.log" 2>&1
        render=$(sed -n 's/.*Collected : *\([0-9]*\).*/\1/p' "$TMP/cg.log")
        per_pixel=$(sed -n 's/.* \([0-9.]*\) rays\/pixel.*/\1/p' "$TMP/cg.log")
        awk -v sh="$shadows" -v t="$total" -v r="$render" -v p="$per_pixel" 'BEGIN {
            rays = p * 512 * 512; printf "%-8s %14d %16d %12d %10.1f\n", sh, t, r, rays, r / rays }'
    done
    echo "(profiles: $OUT/callgrind.lecture1_{off,on}.out, for callgrind_annotate)"
fi

# ---------------------------------------------------------------- error
if part error; then
    REF_SPP=${REF_SPP:-4096}
    grep -v '^#' bench/error_scenes.txt | while read -r name scene size max_spp nee_target; do
        [ -n "$name" ] || continue
        want="scene $scene sha256 $(sha256sum "$scene" | cut -d' ' -f1) size $size spp $REF_SPP"
        if [ ! -f "bench/refs/$name.pfm" ] || [ "$(cat "bench/refs/$name.meta" 2>/dev/null)" != "$want" ]; then
            echo
            echo "== reference for $name missing or stale: rendering it (make bench-refs; minutes)"
            REF_SPP=$REF_SPP bench/refs.sh "$BUILD" "$name"
        fi
        echo
        echo "== error: $name at $size (shipped size reduced for time), doubling spp up to $max_spp"
        "$BUILD/bench/bench_error" "$scene" --ref "bench/refs/$name.pfm" --size "$size" \
            --max-spp "$max_spp" --out "$OUT" --name "$name" --nee-target "$nee_target"
        gnuplot -e "dir='$OUT'; name='$name'" bench/plot_error.gp
        echo "plot: $OUT/${name}_error.png, data: $OUT/${name}_*.csv"
    done
fi
# ---------------------------------------------------------------- denoise
if part denoise; then
    echo
    echo "== denoise: rt_denoise on a synthetic 512×512 image (bench_denoise)"
    "$BUILD/bench/bench_denoise" --size 512 --reps "${DENOISE_REPS:-5}" --threads "1,$CORES"
    REF_SPP=${REF_SPP:-4096}
    DENOISE_MAX_SPP=${DENOISE_MAX_SPP:-256}
    mkdir -p "$OUT/denoise" bench/refs
    # name, scene, size: smallpt and cornell at the error benchmark's sizes;
    # bunny is not an error scene, so its reference is rendered here.
    for spec in "smallpt scenes/smallpt.json 256x192" "cornell scenes/cornell.json 256x256" \
                "bunny scenes/bunny.json 192x192"; do
        read -r name scene size <<< "$spec"
        ensure_ref "$name" "$scene" "$size" "$REF_SPP"
        echo
        echo "== denoise: $name at $size, raw and denoised up to $DENOISE_MAX_SPP spp"
        "$BUILD/bench/bench_error" "$scene" --ref "bench/refs/$name.pfm" --size "$size" \
            --max-spp "$DENOISE_MAX_SPP" --out "$OUT/denoise" --name "$name" --variants denoised
        gnuplot -e "dir='$OUT/denoise'; name='$name'" bench/plot_error.gp
        echo "plot: $OUT/denoise/${name}_error.png, data: $OUT/denoise/${name}_{full,denoised}.csv"
    done
fi

# ---------------------------------------------------------------- estimate, split
# name, reference, scene, size, reference spp (ESTIMATE_REF_SPP overrides
# it): the reduced sizes of bench/README.md "Error estimate", whose
# NAME_small references its "Denoising" runs use too; materials is
# firefly-bound, so its reference has twice the samples; and materials at
# its own 660×560, where its highlights cover pixels (its reference takes
# about 24 CPU minutes: at 1024 spp its own noise, under-read by its halves'
# estimate, made the truth up to 1.2× too high, bench/README.md "Error
# estimate"); the materials issue's other scenes at the error part's sizes,
# sharing its references, except lights: its 4096-spp reference's own
# relMSE (9.4e-4) is 31 and 71 % of the truth at 512 and 1024 spp; the
# 32768-spp one's (1.2e-4, about 11 CPU minutes) is 4 and 9 %.
ESTIMATE_SCENES=("cornell cornell_small scenes/cornell.json 128x128 4096"
                 "smallpt smallpt_small scenes/smallpt.json 128x96 4096"
                 "bunny bunny_small scenes/bunny.json 96x96 4096"
                 "materials materials_small scenes/materials.json 96x72 8192"
                 "materials_660x560 materials_660x560 scenes/materials.json 660x560 4096"
                 "sky sky scenes/sky.json 128x96 4096"
                 "panel panel scenes/panel.json 128x96 4096"
                 "lights lights_32768 scenes/lights.json 160x120 32768")

if part estimate; then
    ESTIMATE_MAX_SPP=${ESTIMATE_MAX_SPP:-256}
    mkdir -p "$OUT/estimate" bench/refs
    for spec in "${ESTIMATE_SCENES[@]}"; do
        read -r name ref_name scene size ref_spp <<< "$spec"
        ref_spp=${ESTIMATE_REF_SPP:-$ref_spp}
        ref=bench/refs/$ref_name
        ensure_ref "$ref_name" "$scene" "$size" "$ref_spp"
        echo
        echo "== estimate: $name at $size, the even/odd halves' estimate against the truth up to $ESTIMATE_MAX_SPP spp"
        "$BUILD/bench/bench_estimate" "$scene" --ref "$ref.pfm" --size "$size" \
            --max-spp "$ESTIMATE_MAX_SPP" --out "$OUT/estimate" --name "$name" --halves aov \
            | tee "$OUT/estimate/estimate_$name.txt"
        gnuplot -e "dir='$OUT/estimate'; name='$name'" bench/plot_estimate.gp
        awk -F, 'NR > 1 { r = $9; if (r < 0.7 || r > 1.3) { bad = bad sprintf(" %d spp (%.2f)", $1, r) } }
                 END { print "target ±30 %: " (bad ? "missed at" bad : "met at every count") }' \
            "$OUT/estimate/estimate_$name.csv"
        echo "plot: $OUT/estimate/estimate_$name.png, data: $OUT/estimate/estimate_$name.{csv,txt}"
    done
fi

# The denoised image's error measured on an independent render (bench_split;
# not in the default parts: about 8 minutes on 2 cores).
if part split; then
    SPLIT_MAX_SPP=${SPLIT_MAX_SPP:-1024}
    mkdir -p "$OUT/split" bench/refs
    for spec in "${ESTIMATE_SCENES[@]}"; do
        read -r name ref_name scene size ref_spp <<< "$spec"
        ensure_ref "$ref_name" "$scene" "$size" "${ESTIMATE_REF_SPP:-$ref_spp}"
        max=$SPLIT_MAX_SPP
        [[ $name == materials_660x560 && $max -gt 256 ]] && max=256
        echo
        echo "== split: $name at $size up to $max spp"
        "$BUILD/bench/bench_split" "$scene" --ref "bench/refs/$ref_name.pfm" --size "$size" \
            --max-spp "$max" | tee "$OUT/split/split_$name.txt"
    done
fi

echo
echo "== done, load average $(cut -d' ' -f1-3 /proc/loadavg); log: $OUT/bench.log"
