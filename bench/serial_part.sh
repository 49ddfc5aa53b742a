#!/bin/sh
# serial_part.sh KERNEL_RATE RUNDIR [ROUNDS [REPEATS]]: the part of a step
# that does not scale with threads, and the speed-up it predicts for
# bigger machines (issue 18; docs/performance.md "The serial part").
#
# Runs bench/kernel's tumbler-kernel-rate on RUNDIR's newest checkpoint at 1
# and 2 threads in interleaved rounds (default 5, REPEATS steps each,
# default 40) and takes the medians of each part's ns/particle. With
# T(p) = T(1) (f + (1 - f) / p), two thread counts give
#     f = 2 T(2) / T(1) - 1
# and the speed-up on P cores S(P) = 1 / (f + (1 - f) / P). f lumps
# together what does not scale on this machine: code that runs on one
# thread, the barriers, and the second thread's share of memory bandwidth;
# the prediction holds only as far as those stay what they are here (a
# machine with more memory channels does better, one thread per core
# beside other jobs worse). Run it under bench/quiet.sh.
set -eu
bin=${1:?usage: serial_part.sh KERNEL_RATE RUNDIR [ROUNDS [REPEATS]]}
run=${2:?usage: serial_part.sh KERNEL_RATE RUNDIR [ROUNDS [REPEATS]]}
rounds=${3:-5}
reps=${4:-40}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
r=1
while [ "$r" -le "$rounds" ]; do
    for t in 1 2; do
        OMP_WAIT_POLICY=passive "$bin" "$run" "$reps" "$t" > "$tmp/out" 2>/dev/null
        # part name, ns/particle
        sed -n 's/^\(pair pass alone\).*: *\([0-9.]*\) ns.*/kernel \2/p;
                s/^\(force pass\).*: *\([0-9.]*\) ns.*/forces \2/p;
                s/^neighbour list build.*: *\([0-9.]*\) ns.*/build \1/p;
                s/^whole step.*: *\([0-9.]*\) ns.*/step \1/p' "$tmp/out" >> "$tmp/t$t"
    done
    r=$((r + 1))
done
python3 - "$tmp/t1" "$tmp/t2" "$rounds" <<'EOF'
import statistics, sys
def read(path):
    parts = {}
    for line in open(path):
        k, v = line.split()
        parts.setdefault(k, []).append(float(v))
    return {k: statistics.median(v) for k, v in parts.items()}
t1, t2 = read(sys.argv[1]), read(sys.argv[2])
print("medians of %s rounds, ns per particle (1 thread CPU time, 2 threads wall time):" % sys.argv[3])
print("%-8s %10s %10s %9s %7s %9s %9s" % ("part", "1 thread", "2 threads", "speed-up", "f", "16 cores", "64 cores"))
for k in ("kernel", "forces", "build", "step"):
    if k not in t1 or k not in t2:
        continue
    f = max(0.0, 2.0 * t2[k] / t1[k] - 1.0)
    s = lambda p: 1.0 / (f + (1.0 - f) / p)
    print("%-8s %10.1f %10.1f %9.2f %7.3f %9.1f %9.1f" % (k, t1[k], t2[k], t1[k] / t2[k], f, s(16), s(64)))
print("f: the part that did not scale from 1 to 2 threads; 16/64 cores: 1 / (f + (1 - f) / P)")
EOF
