#!/usr/bin/env bash
# docker/slurm/render.sh against a stand-in for sbatch that runs each job at once, in order
# (array tasks one after the other, with SLURM_ARRAY_TASK_ID set): the tasks' command lines,
# their quoting and the stitch give the local render's bytes.
#
# Usage: slurm_test.sh TESSERA SOURCE_DIR
set -euo pipefail
tessera=$(realpath "$1")
source_dir=$(realpath "$2")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/bin" "$tmp/with space"

cat >"$tmp/bin/sbatch" <<'SBATCH'
#!/usr/bin/env bash
# Runs the job now: --array=A-B, --output (with %a), --wrap; other options are accepted.
set -euo pipefail
array="" output="" wrap=""
while (($#)); do
    case $1 in
        --array=*) array=${1#--array=} ;;
        --output=*) output=${1#--output=} ;;
        --wrap) wrap=$2; shift ;;
        --parsable|--job-name=*|--cpus-per-task=*|--dependency=*|--partition=*) ;;
        *) echo "sbatch stand-in: unexpected $1" >&2; exit 2 ;;
    esac
    shift
done
id=$((RANDOM + 1000))
if [[ -n $array ]]; then
    for ((i = ${array%-*}; i <= ${array#*-}; i++)); do
        SLURM_ARRAY_TASK_ID=$i SLURM_CPUS_PER_TASK=1 sh -c "$wrap" >"${output//%a/$i}" 2>&1
    done
else
    sh -c "$wrap" >"$output" 2>&1
fi
echo "$id"
SBATCH
chmod +x "$tmp/bin/sbatch"

scene="$source_dir/scenes/whitted.json"
"$tessera" render "$scene" -o "$tmp/local.png"
PATH="$tmp/bin:$PATH" TESSERA="$tessera" \
    "$source_dir/docker/slurm/render.sh" "$scene" "$tmp/with space/out.png" 3 --partition=cpu
cmp "$tmp/local.png" "$tmp/with space/out.png"
tiles=$(ls "$tmp/with space/out.png.tiles/"tile-*.png | wc -l)
[[ $tiles == 3 ]] || { echo "FAIL: $tiles tiles, not 3" >&2; exit 1; }
echo "ok: 3 array tasks and the stitch give the local render's bytes"

# A bad N is refused before anything is submitted.
if PATH="$tmp/bin:$PATH" "$source_dir/docker/slurm/render.sh" "$scene" "$tmp/x.png" 0 2>"$tmp/err"; then
    echo "FAIL: N = 0 accepted" >&2; exit 1
fi
grep -q "positive integer" "$tmp/err" || { echo "FAIL: $(cat "$tmp/err")" >&2; exit 1; }
echo "ok: N = 0 refused"
