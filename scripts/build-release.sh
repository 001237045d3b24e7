#!/usr/bin/env bash
# Builds the release preset (build/release) with profile-guided optimisation of the renderer:
#
#   scripts/build-release.sh [CONFIGURE_ARGUMENT...] [-- TARGET...]
#
# 1. The pgo-train preset (build/pgo-train) builds the `tessera` client and `render_bench`
#    with the renderer instrumented, and renders with them on one thread every example scene
#    (scenes/*.json, and the SPD scenes under --spd) and a terrain of 200k triangles (the
#    packets of large meshes, which no example scene has): those renders are the profile
#    (build/pgo-profile).
# 2. The release preset builds with that profile (TESSERA_PGO=use), and the arguments before
#    `--` go to its configure step; the targets after `--` are built (all of them when none
#    are named; `tessera` always).
# 3. The release `tessera` renders the same scenes, and its images must be the training
#    build's byte for byte: the profile may move branches and inlining, never the arithmetic.
#
# The profile is made again only when the instrumented build changed (about 30 s); whitted
# at 1920x1080 then traces about 8% faster than without it (docs/architecture.md, "Fast").
set -euo pipefail
cd "$(dirname "$0")/.."

configure=()
targets=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
    configure+=("$1")
    shift
done
[ $# -gt 0 ] && shift
targets=("$@")

profile=build/pgo-profile
train=build/pgo-train
# The instrumented renderer, and the profile it renders when it is newer than the profile.
cmake --preset pgo-train -DTESSERA_PGO_DIR="$PWD/$profile" >/dev/null
cmake --build --preset pgo-train --target tessera render_bench
scenes=(scenes/*.json scenes/spd/*.nff)
render_all() {  # render_all TESSERA OUT_DIR
    mkdir -p "$2"
    for scene in "${scenes[@]}"; do
        local spd=()
        [[ "$scene" == *.nff ]] && spd=(--spd)
        "$1" render "$scene" -o "$2/$(basename "$scene").pfm" --threads 1 "${spd[@]}" >/dev/null
    done
}
if [ ! -e "$profile/trained.stamp" ] || [ "$train/client/tessera" -nt "$profile/trained.stamp" ] ||
    [ "$train/bench/render_bench" -nt "$profile/trained.stamp" ]; then
    echo "build-release: making the renderer's profile (${#scenes[@]} scenes and a terrain, one thread)"
    rm -rf "$profile" "$train/images"
    render_all "$train/client/tessera" "$train/images"
    "$train/bench/render_bench" --size 960x540 --threads 1 --repeat 1 terrain:200000 >/dev/null
    touch "$profile/trained.stamp"
fi

cmake --preset release -DTESSERA_PGO=use -DTESSERA_PGO_DIR="$PWD/$profile" "${configure[@]}"
if [ ${#targets[@]} -eq 0 ]; then
    cmake --build --preset release
else
    cmake --build --preset release --target tessera "${targets[@]}"
fi

render_all build/release/client/tessera build/release/pgo-check
for scene in "${scenes[@]}"; do
    name="$(basename "$scene").pfm"
    if ! cmp -s "$train/images/$name" "build/release/pgo-check/$name"; then
        echo "build-release: $scene renders differently with the profile than without" >&2
        exit 1
    fi
done
echo "build-release: ${#scenes[@]} scenes render the same bytes with the profile as without"
