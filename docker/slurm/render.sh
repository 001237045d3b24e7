#!/usr/bin/env bash
# Renders SCENE on a Slurm cluster: an array of N tasks, task I rendering tile I of N with
# `tessera render --tiles N --index I`, and a stitch that runs once all of them succeeded.
#
#   docker/slurm/render.sh SCENE OUT.png N [sbatch options for the tile tasks...]
#   docker/slurm/render.sh scenes/soft-shadows.json soft.png 16 --partition=cpu
#
# The tiles and their logs go to OUT.tiles/ beside OUT (a file system the nodes share).
# `tessera` must be on the nodes' PATH, or named by $TESSERA. A failed task fails the stitch
# (afterok), and `tessera stitch` refuses a missing or foreign tile anyway; rerun the array
# task that failed (`sbatch --array=I ...`) and the stitch.
set -euo pipefail
if (($# < 3)); then
    echo "usage: $0 SCENE OUT N [sbatch options...]" >&2
    exit 2
fi
scene=$(realpath "$1")
out=$(realpath -m "$2")
n=$3
shift 3
[[ $n =~ ^[1-9][0-9]*$ ]] || { echo "$0: N must be a positive integer, not $n" >&2; exit 2; }
# The paths go into the tasks' shell commands between single quotes.
[[ $scene$out${TESSERA:-} != *"'"* ]] || { echo "$0: a path with a ' in it" >&2; exit 2; }
tessera=${TESSERA:-tessera}
tiles="$out.tiles"
mkdir -p "$tiles"

# Each task renders on the cores Slurm gave it.
array=$(sbatch --parsable --job-name=tessera-tiles --array="0-$((n - 1))" \
    --cpus-per-task="${TESSERA_CPUS:-2}" --output="$tiles/tile-%a.log" "$@" \
    --wrap "exec '$tessera' render '$scene' --tiles $n --index \"\$SLURM_ARRAY_TASK_ID\" \
--threads \"\${SLURM_CPUS_PER_TASK:-0}\" -o '$tiles/tile-'\"\$SLURM_ARRAY_TASK_ID\"'.png'")
array=${array%%;*}  # --parsable: "jobid[;cluster]"
stitch=$(sbatch --parsable --job-name=tessera-stitch --dependency="afterok:$array" \
    --output="$tiles/stitch.log" \
    --wrap "exec '$tessera' stitch '$scene' -o '$out' '$tiles'/tile-*.png")
echo "tiles: job $array (array 0-$((n - 1))), stitch: job ${stitch%%;*}, output $out"
