#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# One task of the tile array that submit.sh submits: renders tile SLURM_ARRAY_TASK_ID of
# SPHOCC_TILES to SPHOCC_TILE_DIR/tile_K.exr, with its stats beside it.
#SBATCH --job-name=sphocc-tile
set -euo pipefail
k=${SLURM_ARRAY_TASK_ID:?run as an array task (submit.sh)}
# shellcheck disable=SC2086  # SPHOCC_RENDER_FLAGS is a list of flags
exec "$SPHOCC" render "$SPHOCC_SCENE" --tile "$k/$SPHOCC_TILES" \
    -o "$SPHOCC_TILE_DIR/tile_$k.exr" --stats "$SPHOCC_TILE_DIR/tile_$k.json" \
    --threads "${SLURM_CPUS_PER_TASK:-0}" $SPHOCC_RENDER_FLAGS
