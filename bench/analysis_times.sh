#!/bin/sh
# Wall time and peak memory of each tumbler-analyze product on a synthetic
# output of run-B size (bench/make_big_output.py: 45 000 particles, 4000
# profiles x 360 slices, 40 frames), one product at a time:
#   sh bench/analysis_times.sh [BUILD]      # BUILD: the build folder (default build)
# The output is kept in bench/out/big (not committed) and reused. Prints a
# Markdown table; a product this build does not have is listed as such.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$top/build}" && pwd)
analyze="$build/analysis/tumbler-analyze"
[ -x "$analyze" ] || { echo "analysis_times: no $analyze (build first: sh scripts/build)" >&2; exit 1; }
big="$top/bench/out/big"
work="$top/bench/out/times"
if [ ! -f "$big/output/run.h5" ]; then
    HDF5_PLUGIN_PATH="$build/hdf5-plugins" /usr/bin/python3 "$top/bench/make_big_output.py" "$big" 2> /dev/null
fi
rm -rf "$work"
mkdir -p "$work"
last=4000

echo "machine: $(nproc) cores, $(sed -n 's/^model name[^:]*: //p' /proc/cpuinfo | head -n 1)"
echo "input: $big (45 000 particles, 4000 profiles x 360 slices, 40 frames)"
echo
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| product | wall | CPU (user + sys) | peak memory |"
echo "|---|---|---|---|"
row() {
    label=$1
    shift
    if "$analyze" "$1" --help 2>&1 | grep -q "unknown command"; then
        echo "| \`$label\` | not in this build | | |"
        return
    fi
    if /usr/bin/time -f "%e %U %S %M" -o "$work/time" "$analyze" "$@" > "$work/out" 2> "$work/err"; then
        set -- $(tail -n 1 "$work/time")
        echo "| \`$label\` | $1 s | $(awk "BEGIN { print $2 + $3 }") s | $(($4 / 1024)) MB |"
    else
        echo "| \`$label\` | failed: $(head -n 1 "$work/err") | | |"
    fi
}
cd "$work"
row "spacetime" spacetime "$big"
row "profiles --at $last --average 10" profiles "$big" --at $last --average 10
row "radial --at $last --average 10" radial "$big" --at $last --average 10
for s in b m s; do row "surface --species $s" surface "$big" --species $s -o surface-$s; done
for v in top bottom species:b slices:90,180,270; do
    row "render --at $last --view $v" render "$big" --at $last --view "$v" -o "render-$(echo "$v" | tr ':,' '--')"
done
row "bands" bands "$big"
row "merge --event 1" merge "$big" --event 1
row "report (all of the above)" report "$big" -o "$work/report"
