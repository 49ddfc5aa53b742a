#!/bin/sh
# The figures and tables of docs/validation.md from the validation runs.
#   sh runs/validation/figures.sh WORKDIR [OUTDIR]
# WORKDIR: the runs (runs/validation/run.sh WORKDIR); OUTDIR (default
# docs/validation): PNG and CSV files, and summary.txt with the numbers the
# document quotes. A run that has not reached a figure's revolution is
# skipped with a note. A run continued from a committed state (run.sh) has
# its earlier records in records.h5 and no earlier frames: the profile
# figures use both records together, the frame figures what frames there are.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
work=${1:?usage: figures.sh WORKDIR [OUTDIR]}
out=${2:-"$src/docs/validation"}
analyze=${ANALYZE:-$src/build/analysis/tumbler-analyze}
tumbler=${TUMBLER:-$src/build/tumbler}
mkdir -p "$out"
summary="$out/summary.txt.tmp"      # summary.txt is replaced only by a complete one
: > "$summary"
say() { echo "$*" | tee -a "$summary"; }
revs() { "$tumbler" info --json "$1" 2>/dev/null | jq -r .revolutions_done; }   # docs/json.md
# records RUN: what the profile commands read: RUN itself, or for a run
# continued from a committed state its records.h5 and run.h5 together
records() {
    if [ -f "$1/records.h5" ]; then
        py=/usr/bin/python3; [ -x "$py" ] || py=python3
        HDF5_PLUGIN_PATH=${HDF5_PLUGIN_PATH:-$src/build/hdf5-plugins} \
            "$py" "$here/records_h5.py" "$1" "$out/tmp-$(basename "$1")-records.h5" "$1/records.h5" > /dev/null
        echo "$out/tmp-$(basename "$1")-records.h5"
    else
        echo "$1"
    fi
}

# 1. radial segregation: revolutions 26-35 of each seed of NAME-seed1..3,
# and the spread over the seeds (spread.py's options after NAME)
radial_seeds() {
    name=$1; shift
    csvs=""
    for s in 1 2 3; do
        run="$work/$name-seed$s"
        r=$(revs "$run" || true)
        if [ -z "$r" ] || [ "$r" -lt 35 ]; then say "$name-seed$s: at revolution ${r:-none}, not yet 35: skipped"; continue; fi
        "$analyze" radial "$run" --at 35 --average 10 -o "$out/$name-seed$s-35" | head -n 1 | tee -a "$summary"
        csvs="$csvs $out/$name-seed$s-35.csv"
    done
    if [ -n "$csvs" ]; then python3 "$here/spread.py" "$@" --contrast m $csvs | tail -n 5 | tee -a "$summary"; fi
}
d30=wall:-14.5:-12.5,core:-9.5:-7.5,surface:-5.5:-4.5
radial_seeds radial                        # D = 40 (run C's cross-section)
r=$(revs "$work/radial-seed1" || true)         # and seed 1 ten revolutions earlier
if [ -n "$r" ] && [ "$r" -ge 25 ]; then
    "$analyze" radial "$work/radial-seed1" --at 25 --average 10 -o "$out/radial-seed1-25" | head -n 1 | tee -a "$summary"
fi
radial_seeds radial30 --regions "$d30"     # D = 30 (run A's), the short cylinder

# 2. the D = 30 drum (the axial runs): radial profile from the frames (every
# 5 revolutions) up to the paper's 37, radial contrast and axial index over time
for name in axial-3species axial-2species; do
    run="$work/$name"
    r=$(revs "$run" || true)
    if [ -z "$r" ] || [ "$r" -lt 5 ]; then say "$name: at revolution ${r:-none}: skipped"; continue; fi
    say "$name: at revolution $r"
    prof=$(records "$run")
    at=$r; [ "$at" -gt 35 ] && at=35
    "$analyze" radial "$run" --at "$at" --average 7 -o "$out/$name-radial" | head -n 1 | tee -a "$summary"
    python3 "$here/spread.py" --regions "$d30" "$out/$name-radial.csv" | tail -n 3 | tee -a "$summary"
    # radial contrast per frame, axial index per 5-revolution window
    k=5
    while [ "$k" -le "$r" ]; do
        rad="(no frame) " ax="(no profiles)"
        if "$analyze" radial "$run" --at "$k" --average 1 -o "$out/tmp-radial" > /dev/null 2>&1; then
            rad=$(python3 "$here/spread.py" --regions "$d30" "$out/tmp-radial.csv" | tail -n 3 |
                  sed -n 's/^\([a-z]*\) .*phi_m \([0-9.]*\) .*phi_s \([0-9.]*\) .*/\1 m \2 s \3/p;
                          s/^\([a-z]*\) .*phi_s \([0-9.]*\) .*/\1 s \2/p' | tr '\n' ' ')
        fi
        if "$analyze" profiles "$prof" --at "$k" --average 5 -o "$out/tmp-profile" > /dev/null 2>&1; then
            ax=$(python3 "$here/axial_index.py" "$out/tmp-profile.csv" | sed 's/^[^;]*; //')
        fi
        say "  rev $k: radial $rad| axial $ax"
        k=$((k + 5))
        [ "$k" -gt 200 ] && k=$((k + 15))
    done
    rm -f "$out"/tmp-radial.* "$out"/tmp-profile.*
    "$analyze" spacetime "$prof" -o "$out/$name-spacetime" | tail -n 1 | tee -a "$summary"
    rm -f "$out/$name-spacetime.csv"   # every slice at every revolution: the PNG is the figure
    "$analyze" profiles "$prof" --at "$r" --average 10 -o "$out/$name-profiles" | tail -n 1 | tee -a "$summary"
done
# 3.-5. banding NAME (an axial run from revolution 60 on): bands (and what
# they are made of, over the profile window above), their count and width
# over time, and merge events, all with the defaults of docs/analysis.md
# ("bands": the contrast a band needs, its width and life, a merge final);
# the run folder is read whole (its records.h5, then output/run.h5); where
# the particles of the latest merge with frames went; the s and b band widths
# seen from above (the free surface) against from below (through the wall),
# over the last five frames (5 revolutions apart)
banding() {
    name=$1 run="$work/$1"
    r=$(revs "$run" || true)
    if [ -z "$r" ] || [ "$r" -lt 60 ]; then
        say "$name: at revolution ${r:-none}, not yet 60: no bands, merges or surface views"
        return 0
    fi
    "$analyze" bands "$run" -o "$out/$name-bands" 2>/dev/null | grep -v '^wrote' | tee -a "$summary"
    python3 "$here/band_composition.py" "$out/$name-profiles.csv" "$out/$name-bands.csv" | tee -a "$summary"
    python3 "$here/band_count.py" --window 20 "$out/$name-bands.csv" | tee -a "$summary"
    rm -f "$out/$name-bands.csv"   # one row per band and revolution: the PNG and the events are the figure
    # the latest event with frames before and after it (frames come every 5
    # revolutions; a saved state carries none from before its unpack)
    merged=
    for ev in $(grep -v '^#' "$out/$name-bands-events.csv" | tail -n +2 | cut -d, -f1 | sort -rn); do
        if "$analyze" merge "$run" --event "$ev" -o "$out/$name-merge" > "$out/tmp-merge.txt" 2>&1; then
            grep -v '^wrote' "$out/tmp-merge.txt" | tee -a "$summary"
            # the tracked sets before and after (as the paper's Fig. 11); the whole
            # drum's images (0.5 MB each) are left out: NAME-top.png shows it
            rm -f "$out/$name-merge-before-all.png" "$out/$name-merge-after-all.png"
            merged=1
            break
        fi
    done
    [ -n "$merged" ] || say "$name: no merge event with frames before and after it: no merge figure"
    rm -f "$out/tmp-merge.txt"
    tops="" bottoms="" seen=""
    for k in 0 1 2 3 4; do
        at=$((r - 5 * k))
        if "$analyze" render "$run" --at "$at" --view top -o "$out/tmp-top-$k" > "$out/tmp-render.txt" 2>&1 &&
           "$analyze" render "$run" --at "$at" --view bottom -o "$out/tmp-bottom-$k" > /dev/null 2>&1; then
            head -n 1 "$out/tmp-render.txt" | tee -a "$summary"
            tops="$tops $out/tmp-top-$k-axial.csv" bottoms="$bottoms $out/tmp-bottom-$k-axial.csv"
            seen="$seen $k"
        fi
    done
    rm -f "$out/tmp-render.txt"
    if [ -z "$seen" ]; then
        say "$name: no frames at revolutions $((r - 20))-$r: no surface views"
    else
        f0=$(( (r - 20) / 5 * 5 )) f1=$(( r / 5 * 5 ))
        say "$name: band widths seen from above against from below, frames at revolutions $f0-$f1:"
        python3 "$here/surface_bands.py" $tops -- $bottoms | sed "s|$out/||g" | tee -a "$summary"
        python3 "$here/surface_bands.py" --species b $tops -- $bottoms | sed "s|$out/||g" | tee -a "$summary"
        k=${seen# }; k=${k%% *}              # the newest frame drawn
        for v in top bottom; do
            mv "$out/tmp-$v-$k.png" "$out/$name-$v.png"
            mv "$out/tmp-$v-$k-axial.csv" "$out/$name-$v-axial.csv"
        done
    fi
    rm -f "$out"/tmp-top-* "$out"/tmp-bottom-*
}
banding axial-3species
banding axial-2species
say "written to $out"
rm -f "$out"/tmp-*-records.h5
# the files name the runs by WORKDIR and the tree by ., not by this machine's paths
for f in "$out"/*.csv "$summary"; do
    sed -i "s|$work|WORKDIR|g; s|$src/|./|g" "$f"
done
mv "$summary" "$out/summary.txt"
