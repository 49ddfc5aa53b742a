#!/bin/sh
# The validation runs of issue 8 (docs/validation.md), driven by the workflow
# itself: each run is a chain of `tumbler-chain step` calls of at most
# --max-wall seconds, resumable at any time (run this again after a reboot or
# in a later session: finished runs are skipped, the others continue from
# their newest checkpoint).
#   sh runs/validation/run.sh WORKDIR [LANE]
# LANE: radial (the three radial seeds, then the two-component axial run),
# axial (the three-species axial run), radial30 (the three D = 30 radial
# seeds), sensitivity (the D = 30 seeds' sensitivity runs: radial30-capsum-
# and radial30-paperN-seed1..3, labelled so in their scenes and in
# docs/validation.md), any scene's name (that run alone), or both (default: the radial
# and axial lanes at once, one thread each, niced). THREADS=N gives each
# lane N threads (the result is the same bit for bit; `THREADS=2 ... axial`
# puts both cores on one run).
#   sh runs/validation/run.sh WORKDIR save
# packs each run folder's newest checkpoint, its scene, its chain log and
# its records without the frames (records.h5, records_h5.py: profiles and
# energy series, a few hundred kB) into runs/validation/state/NAME.tar, to
# be committed so that a later session on another machine continues the
# run. A run folder missing from WORKDIR is unpacked from there before it
# continues; its output then starts afresh at the checkpoint (the engine is
# told, with --rebuild-output, that the earlier segments stay behind) and
# the earlier records are in the folder's records.h5. The frames are never
# committed: the scene and the checkpoints reproduce them bit for bit.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
work=${1:?usage: run.sh WORKDIR [radial|axial|radial30|sensitivity|both|save|NAME]}
lane=${2:-both}
tumbler=${TUMBLER:-$src/build/tumbler}
threads=${THREADS:-1}
chain=$src/workflow/tumbler-chain
mkdir -p "$work"

revs_done() {   # -> "D T": revolutions completed and the target (docs/json.md)
    "$tumbler" info --json "$1" 2>/dev/null | jq -r '"\(.revolutions_done) \(.revolutions_target)"'
}

one_run() {
    name=$1
    dir=$work/$name
    if [ ! -d "$dir" ] && [ -f "$here/state/$name.tar" ]; then
        # unpacked aside and moved into place only when whole, so that a failed
        # or killed unpack is simply done again by the next call
        rm -rf "$dir.unpack" && mkdir "$dir.unpack"
        if ! tar -C "$dir.unpack" -xf "$here/state/$name.tar"; then
            echo "$(date -u +%FT%TZ) $name: cannot unpack runs/validation/state/$name.tar" >&2
            return 1
        fi
        # committed without its segments: the output starts afresh at the checkpoint
        if [ ! -d "$dir.unpack/output" ] &&
           ! "$tumbler" advance "$dir.unpack" --steps 0 --rebuild-output > "$work/$name.unpack.log" 2>&1; then
            echo "$(date -u +%FT%TZ) $name: unpacked, but advance --rebuild-output failed: $work/$name.unpack.log" >&2
            return 1
        fi
        mv "$dir.unpack" "$dir"
        echo "$(date -u +%FT%TZ) $name: continued from runs/validation/state/$name.tar"
    fi
    if [ ! -d "$dir" ] && ! "$tumbler" init "$here/$name.scene" "$dir" > "$work/$name.init.log" 2>&1; then
        echo "$(date -u +%FT%TZ) $name: tumbler init failed: $work/$name.init.log" >&2
        return 1
    fi
    while :; do
        set -- $(revs_done "$dir")
        if [ $# -eq 2 ] && [ "$1" -ge "$2" ]; then
            echo "$(date -u +%FT%TZ) $name: at its target ($1 of $2 revolutions)"
            return 0
        fi
        rc=0
        nice -n 19 "$chain" step "$dir" --max-wall 1800 --threads "$threads" --tumbler "$tumbler" || rc=$?
        case $rc in
        0) ;;
        3|75) sleep 60 ;;
        *) echo "$(date -u +%FT%TZ) $name: tumbler-chain step exited $rc: stopping this run" >&2
           return 1 ;;
        esac
    done
}

radial_lane() {
    for s in 1 2 3; do one_run radial-seed$s || :; done
    one_run axial-2species
}

# save: run folders are packed only when no lane is advancing them (run.h5
# is first brought up to date, which takes the run's lock); a run that
# cannot be packed keeps its previous tar and makes the exit status 1.
save_runs() {
    mkdir -p "$here/state"
    py=/usr/bin/python3; [ -x "$py" ] || py=python3   # Debian's, with h5py
    tmp=$(mktemp -d)
    trap 'rm -rf "$tmp"' EXIT
    failed=0
    for scene in "$here"/*.scene; do
        name=$(basename "$scene" .scene)
        dir=$work/$name
        [ -d "$dir/checkpoints" ] || continue
        newest=$(ls "$dir/checkpoints" | grep '^ckpt-.*\.h5$' | sort | tail -n 1)
        if [ -z "$newest" ]; then
            echo "$name: no checkpoint in $dir/checkpoints: not packed" >&2; failed=1; continue
        fi
        rc=0
        "$tumbler" advance "$dir" --steps 0 > "$tmp/advance.log" 2>&1 || rc=$?
        if [ "$rc" -ne 0 ]; then
            echo "$name: not packed: tumbler advance --steps 0 exited $rc ($( [ "$rc" = 75 ] && echo 'a lane is advancing it: stop it first' || tail -n 1 "$tmp/advance.log"))" >&2
            failed=1; continue
        fi
        # the records: run.h5's, after those of an earlier machine (records.h5 of an unpacked run)
        rm -f "$tmp/records.h5"
        set --
        [ -f "$dir/records.h5" ] && set -- "$dir/records.h5"
        if ! HDF5_PLUGIN_PATH=${HDF5_PLUGIN_PATH:-$src/build/hdf5-plugins} \
                "$py" "$here/records_h5.py" "$dir" "$tmp/records.h5" "$@" > /dev/null; then
            echo "$name: not packed: records_h5.py failed (h5py missing? apt install python3-h5py)" >&2
            failed=1; continue
        fi
        set -- -C "$dir" scene.ini "checkpoints/$newest"
        [ -f "$dir/chain.log" ] && set -- "$@" chain.log
        set -- "$@" -C "$tmp" records.h5
        if ! tar -cf "$here/state/.$name.tar.tmp" "$@"; then
            rm -f "$here/state/.$name.tar.tmp"
            echo "$name: not packed: tar failed" >&2; failed=1; continue
        fi
        mv "$here/state/.$name.tar.tmp" "$here/state/$name.tar"
        echo "$name: $("$tumbler" info --json "$dir" | jq -r '"\(.revolutions_done) of \(.revolutions_target)"'), $(du -h "$here/state/$name.tar" | cut -f1)"
    done
    return $failed
}

case $lane in
save) save_runs ;;
radial) radial_lane ;;
radial30) for s in 1 2 3; do one_run radial30-seed$s || :; done ;;
sensitivity) for s in 1 2 3; do one_run radial30-capsum-seed$s || :; one_run radial30-paperN-seed$s || :; done ;;
axial) one_run axial-3species ;;
both) radial_lane & one_run axial-3species & wait ;;
*) if [ -f "$here/$lane.scene" ]; then one_run "$lane"
   else echo "run.sh: unknown lane $lane (radial, axial, radial30, sensitivity, both, save or a scene's name)" >&2; exit 1
   fi ;;
esac
