#!/bin/bash
# render.sbatch: one task of a whitted animation on a Slurm array (docs/farm.md).
# Task i of FRAMES x TILES renders frame FIRST + (i-1) / TILES, tile (i-1) % TILES + 1,
# on the cores Slurm gives it. Submit it from the folder the parts go to:
#
#   export WHITTED=/path/to/whitted SCENE=/path/to/scene.gltf FIRST=0 TILES=4
#   sbatch --array=1-$((12 * TILES)) --cpus-per-task=1 --wait render.sbatch
#
# WHITTED_ARGS adds options shared by every task (size, spp, seed, layers).
#SBATCH --job-name=whitted
#SBATCH --output=logs/%A_%a.out
set -euo pipefail
i=$((SLURM_ARRAY_TASK_ID - 1))
frame=$((FIRST + i / TILES))
tile=$((i % TILES + 1))
# shellcheck disable=SC2086 # WHITTED_ARGS is a list of options
exec "$WHITTED" render "$SCENE" $WHITTED_ARGS --threads "${SLURM_CPUS_PER_TASK:-1}" -q \
  --frames "$frame-$frame" --tile "$tile/$TILES" -o "parts/t$tile.####.exr"
