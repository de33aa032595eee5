#!/bin/sh
# Run a command in a scratch worktree of this repository's HEAD with a trial's patch applied
# (trials kept as a patch, docs/trials/*.patch; docs/trials/world_variants.py changes a line of
# the working tree's world instead), with this checkout's data/ folders linked in. Those links
# are the checkout's own data: anything the command writes under data/ lands there, so it must
# write elsewhere (a --sim-dir of its own for each world). Uncommitted changes are not in the
# worktree. The worktree is removed after, or when the script is stopped.
#
#   docs/trials/patched.sh docs/trials/cutting_edge_down.patch "$PWD/.venv/bin/python" \
#       -m scripts.candidate_physics --tasks cutting_lasagna --sim-dir /tmp/edge_runs --out F.csv
set -e
root=$(cd "$(dirname "$0")/../.." && pwd)
patch=$(realpath "$1")
shift
tree=$(mktemp -d)
git -C "$root" worktree add -q --detach "$tree" HEAD
trap 'git -C "$root" worktree remove --force "$tree"' EXIT
git -C "$tree" apply "$patch"
for d in "$root"/data/*; do
    [ -e "$tree/data/$(basename "$d")" ] || ln -s "$d" "$tree/data/"
done
echo "patched.sh: $(basename "$patch") on $(git -C "$root" rev-parse --short HEAD) in $tree" >&2
cd "$tree"
"$@" &
child=$!
trap 'kill "$child" 2>/dev/null; exit 1' INT TERM HUP
wait "$child"
