#!/bin/sh
# Run a command in a scratch worktree of HEAD with a trial's patch applied and this checkout's
# data/ linked in (read only: the command must write elsewhere); the worktree is removed after.
#
#   docs/trials/patched.sh docs/trials/cutting_edge_down.patch "$PWD/.venv/bin/python" \
#       -m scripts.check_trials --tasks cutting_lasagna --sim-dir /tmp/edge_runs --out F.csv
set -e
root=$(git rev-parse --show-toplevel)
patch=$(realpath "$1")
shift
tree=$(mktemp -d)
git -C "$root" worktree add -q --detach "$tree" HEAD
trap 'git -C "$root" worktree remove --force "$tree"' EXIT
git -C "$tree" apply "$patch"
for d in "$root"/data/*; do
    [ -e "$tree/data/$(basename "$d")" ] || ln -s "$d" "$tree/data/"
done
cd "$tree" && "$@"
