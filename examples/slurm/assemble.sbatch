#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The job submit.sh makes depend on the tile array: joins the SPHOCC_TILES tiles into SPHOCC_OUT
# and their stats into SPHOCC_OUT's name with .stats.json. assemble refuses a missing tile.
#SBATCH --job-name=sphocc-assemble
set -euo pipefail
tiles=() stats=""
for ((k = 0; k < SPHOCC_TILES; ++k)); do
    tiles+=("$SPHOCC_TILE_DIR/tile_$k.exr")
    stats+="${stats:+,}$SPHOCC_TILE_DIR/tile_$k.json"
done
exec "$SPHOCC" assemble "${tiles[@]}" -o "$SPHOCC_OUT" --tile-stats "$stats" \
    --stats "${SPHOCC_OUT%.*}.stats.json"
