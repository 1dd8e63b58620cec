#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Builds the libFuzzer targets (clang, ASan + UBSan, whole library instrumented) in build-fuzz/
# and runs each for a bounded time from a seed corpus made of tests/corpus and data/.
# Usage: fuzz/run.sh [seconds-per-target] [target...]   (default 15 s each, all six targets)
# Environment: SPHOCC_FUZZ_BUILD (build folder, default build-fuzz), SPHOCC_FUZZ_JOBS (build
# parallelism, default 2), SPHOCC_FUZZ_SEED (libFuzzer's -seed; unset: a random seed per run, set
# in CI so that a run explores the same inputs every time). A crash leaves crash-* files in build-fuzz/findings/<target>/ and
# makes the script exit 1; the summary line per target gives executions per second.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-15}"
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(fuzz_mesh fuzz_scene fuzz_gltf fuzz_spheres fuzz_sph fuzz_delaunay)
build="${SPHOCC_FUZZ_BUILD:-$here/build-fuzz}"
jobs="${SPHOCC_FUZZ_JOBS:-2}"
seed_flag=()
[ -n "${SPHOCC_FUZZ_SEED:-}" ] && seed_flag=(-seed="$SPHOCC_FUZZ_SEED")
[ -n "${SPHOCC_FUZZ_RUNS:-}" ] && seed_flag+=(-runs="$SPHOCC_FUZZ_RUNS")

flags="-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g"
# The configure log goes inside the build folder (not beside it, in the checkout).
mkdir -p "$build"
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_FLAGS="$flags" -DSPHOCC_NATIVE=OFF \
    -DSPHOCC_BUILD_FUZZ=ON -DSPHOCC_BUILD_TESTS=OFF -DSPHOCC_BUILD_BENCH=OFF >"$build/configure.log" 2>&1 ||
    { cat "$build/configure.log"; exit 1; }
cmake --build "$build" --target "${targets[@]}" -- -j"$jobs"

# Seed corpora: the committed bad inputs and the data files, by kind.
seeds="$build/seeds"
rm -rf "$seeds"
mkdir -p "$seeds"/{fuzz_mesh,fuzz_scene,fuzz_gltf,fuzz_spheres,fuzz_sph,fuzz_delaunay}
i=0
for f in "$here"/tests/corpus/mesh/* "$here"/data/meshes/*; do
    # fuzz_mesh reads the extension from the first byte (fuzz_mesh.cpp: 0 off, 1 obj, 2 ply, 3 stl).
    case "$f" in
        *.off) b='\x00' ;; *.obj) b='\x01' ;; *.ply) b='\x02' ;; *.stl) b='\x03' ;; *) b='\x00' ;;
    esac
    { printf "$b"; cat "$f"; } >"$seeds/fuzz_mesh/seed$((i++))"
done
cp "$here"/tests/corpus/scene/*.json "$here"/data/scenes/*.json "$seeds/fuzz_scene/"
for f in "$here"/tests/corpus/gltf/* "$here"/tests/scene/gltf/*.gltf; do
    # fuzz_gltf reads the extension from the first byte (fuzz_gltf.cpp: even .gltf, odd .glb).
    case "$f" in *.glb) b='\x01' ;; *) b='\x00' ;; esac
    { printf "$b"; cat "$f"; } >"$seeds/fuzz_gltf/seed$((i++))"
done
cp "$here"/tests/corpus/spheres/*.json "$seeds/fuzz_spheres/"
cp "$here"/tests/corpus/spheres/*.sph "$seeds/fuzz_sph/"
# Delaunay: a few grids and random sets in each input mode.
python3 - "$seeds/fuzz_delaunay" <<'PY'
import os, random, struct, sys
d = sys.argv[1]; r = random.Random(1)
open(os.path.join(d, "grid"), "wb").write(bytes([1]) + bytes(x for p in range(64) for x in (p % 4, p // 4 % 4, p // 16)))
open(os.path.join(d, "raw"), "wb").write(bytes([0]) + b"".join(struct.pack("<3d", r.random(), r.random(), r.random()) for _ in range(50)))
open(os.path.join(d, "floats"), "wb").write(bytes([2]) + b"".join(struct.pack("<3f", r.random(), r.random(), r.random()) for _ in range(50)))
open(os.path.join(d, "cospherical"), "wb").write(bytes([1]) + bytes(x for p in [(0,0,0),(2,0,0),(0,2,0),(0,0,2),(2,2,0),(2,0,2),(0,2,2),(2,2,2),(1,1,1)] for x in p))
PY

status=0
summary="$build/fuzz-summary.txt"
: >"$summary"
for t in "${targets[@]}"; do
    work="$build/findings/$t"
    mkdir -p "$work/corpus"
    rm -f "$work"/crash-* "$work"/timeout-* "$work"/oom-* "$work"/leak-*
    log="$build/$t.log"
    echo "== $t: ${seconds} s"
    # -rss_limit_mb and -timeout turn a memory blow-up or a hang into a finding too.
    if ! (cd "$work" && ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 \
        LSAN_OPTIONS=suppressions="$here/scripts/lsan-suppressions.txt" \
        "$build/fuzz/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
        -max_len=65536 -print_final_stats=1 "${seed_flag[@]}" "$work/corpus" "$seeds/$t" >"$log" 2>&1); then
        status=1
        echo "$t: FINDING (see $log and $work/crash-* / timeout-* / oom-*)"
        grep -m5 -E "ERROR|SUMMARY|runtime error" "$log" || true
    fi
    runs=$(grep -m1 -oE "stat::number_of_executed_units: *[0-9]+" "$log" | grep -oE "[0-9]+$" || echo 0)
    rate=$(grep -m1 -oE "stat::average_exec_per_sec: *[0-9]+" "$log" | grep -oE "[0-9]+$" || echo 0)
    limit="${seconds} s"
    [ -n "${SPHOCC_FUZZ_RUNS:-}" ] && limit="$SPHOCC_FUZZ_RUNS inputs (cap ${seconds} s)"
    line="$t: $runs executions ($rate exec/s), limit $limit, corpus $(ls "$work/corpus" | wc -l) files"
    echo "$line" | tee -a "$summary"
done
exit $status
