#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Installs everything sphocc needs to build, test and benchmark on Debian 12 (idempotent).
#   scripts/install-deps.sh            build + test dependencies
#   scripts/install-deps.sh --report   also the plotting tools bench/reproduce uses
#   scripts/install-deps.sh --bench    also CGAL, for bench/delaunay's optional comparison only
set -euo pipefail

want_report=0
want_bench=0
for arg in "$@"; do
    case "$arg" in
        --report) want_report=1 ;;
        --bench) want_bench=1 ;;
        -h|--help) sed -n '4,7p' "$0"; exit 0 ;;
        *) echo "install-deps.sh: unknown option '$arg'" >&2; exit 2 ;;
    esac
done

packages=(
    build-essential g++ cmake ninja-build pkg-config git ca-certificates
    clang libclang-rt-14-dev clang-format
    libembree-dev libtbb-dev libassimp-dev libopenexr-dev python3-imath libpng-dev libjpeg-dev zlib1g-dev
    nlohmann-json3-dev libcli11-dev
    libgtest-dev libgmock-dev googletest
    python3 python3-numpy python3-pytest pybind11-dev
    # The Slurm test (tests/e2e/slurm) starts a single-node Slurm authenticated by munge.
    slurm-wlm munge
    # tests/e2e/kubernetes reads the example manifests.
    python3-yaml
    # python3-imath: Debian 12's ImathTargets.cmake (pulled in by OpenEXR's package) names the
    # Python module's library, and find_package(OpenEXR) fails in consumers without it.
)
if [ "$want_report" = 1 ]; then
    packages+=(python3-matplotlib)
fi
if [ "$want_bench" = 1 ]; then
    # CGAL's Delaunay_triangulation_3 is GPL: the library never links it; only the bench does.
    packages+=(libcgal-dev)
fi

missing=()
for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done
if [ "${#missing[@]}" -eq 0 ]; then
    echo "install-deps.sh: all ${#packages[@]} packages already installed"
    exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then
    sudo="sudo"
fi
echo "install-deps.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
