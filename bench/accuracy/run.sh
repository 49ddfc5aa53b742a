#!/bin/sh
# The accuracy study in one command: runs every problem of docs/accuracy.md
# on one core, writes its CSV files and work-precision plots into
# docs/accuracy/ and rewrites the tables and the accuracy bound in
# docs/accuracy.md (between its <!-- study:NAME --> markers).
#   sh bench/accuracy/run.sh            (BUILD=dir to use another build folder)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
build=${BUILD:-$top/build}
bin=$build/bench/accuracy/tumbler-accuracy
if [ ! -x "$bin" ]; then
    cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=Release > /dev/null
    make -C "$build" -j2 tumbler-accuracy > /dev/null
fi
out=$top/docs/accuracy
mkdir -p "$out"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
# one core, no spinning threads: the CPU times are the stepping's alone
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive
start=$(date +%s)
echo "accuracy: head-on collision"
"$bin" headon > "$out/headon.csv"
echo "accuracy: oblique impact on the rough wall"
"$bin" oblique > "$out/oblique.csv"
echo "accuracy: the stiffest scene, explicit against implicit"
"$bin" stiff > "$out/stiff.csv"
echo "accuracy: the drum (settling, short horizon, ${REVS:-2} revolutions of statistics)"
"$bin" drum "$here/drum.scene" "$scratch" "$out/drum_short.csv" "$out/drum_long.csv" "${REVS:-2}"
echo "accuracy: plots"
"$bin" plot "$out/headon.csv" "$out/headon.png" cpu_s e_err "Head-on collision: restitution" "|e - e_exact| / e_exact"
"$bin" plot "$out/oblique.csv" "$out/oblique.png" cpu_s max_err "Oblique impact on the rough wall" "max rel. error (speed, spin)"
"$bin" plot "$out/drum_short.csv" "$out/drum_short.png" cpu_s rms_err_d "Drum: positions after 8 t_c" "rms error / d_s"
"$bin" plot "$out/drum_long.csv" "$out/drum_residual.png" cpu_s residual_per_rev "Drum: energy residual per revolution" "|residual| / (N m g D)"
elapsed=$(( $(date +%s) - start ))
python3 "$here/tables.py" "$top/docs/accuracy.md" "$out" "$elapsed"
echo "accuracy: done in $elapsed s; docs/accuracy.md rewritten"
