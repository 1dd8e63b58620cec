#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Renders a scene as N tiles on a Slurm cluster: an array job with one task per tile, then an
# assemble job that starts when every task has succeeded (docs/distributed.md).
#
#   examples/slurm/submit.sh SCENE OUT.exr|OUT.png N [sphocc render flags...]
#
# The folder of OUT must be shared by the nodes; the tiles and their stats go to OUT's folder,
# in tiles-<name>/. SPHOCC names the sphocc executable (default: sphocc on the PATH). Extra
# sbatch options go in SBATCH_OPTS (for example "--partition=render --cpus-per-task=16").
# Prints the assemble job's id.
set -euo pipefail

if [ "$#" -lt 3 ]; then
    sed -n '7p' "$0" >&2
    exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
scene=$(realpath "$1")
out=$(realpath -m "$2")
n=$3
shift 3
case "$n" in '' | *[!0-9]* | 0) echo "submit.sh: N must be a whole number >= 1" >&2; exit 2 ;; esac

name=$(basename "${out%.*}")
tiles="$(dirname "$out")/tiles-$name"
mkdir -p "$tiles"
export SPHOCC="${SPHOCC:-sphocc}" SPHOCC_SCENE="$scene" SPHOCC_OUT="$out" SPHOCC_TILES="$n"
export SPHOCC_TILE_DIR="$tiles" SPHOCC_RENDER_FLAGS="$*"

# shellcheck disable=SC2086  # SBATCH_OPTS is a list of options
array=$(sbatch --parsable ${SBATCH_OPTS:-} --export=ALL --array="0-$((n - 1))" \
    --output="$tiles/render_%a.log" "$here/render_tile.sbatch")
array=${array%%;*}
# shellcheck disable=SC2086
sbatch --parsable ${SBATCH_OPTS:-} --export=ALL --dependency="afterok:$array" \
    --output="$tiles/assemble.log" "$here/assemble.sbatch"
