#!/bin/sh
# The benchmark of issue 7: run A's settled drum in LAMMPS and in tumbler,
# particle-steps per second of each LAMMPS configuration and of tumbler on 1
# and 2 cores, medians of REPEATS runs taken in turn (every configuration
# once per round), the ratio tumbler / fastest LAMMPS, and a check that the
# LAMMPS drum behaves like tumbler's.
#   sh bench/lammps/run.sh [STEPS [REPEATS [SET]]]
# defaults: 1000 steps per timed run, 3 repeats, SET = all (every
# configuration below); SET = best times only the settings that led that
# sweep (docs/performance.md), on 1 and 2 cores.
# Environment: SCENE (runs/A.scene), WARM (3000 warm-up steps, untimed),
# TUMBLER (build/tumbler), QUIET (bench/quiet.sh: benchmarks take turns and
# background runs pause; QUIET= to skip it).
# What it models and how it differs from tumbler: docs/performance.md.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
steps=${1:-1000}
repeats=${2:-3}
set_=${3:-all}
scene=${SCENE:-"$top/runs/A.scene"}
warm=${WARM:-3000}
tumbler=${TUMBLER:-"$top/build/tumbler"}
quiet=${QUIET-"$top/bench/quiet.sh"}
[ -x "$quiet" ] || quiet=""
case "$steps$repeats$warm" in *[!0-9]*) echo "run.sh: STEPS, REPEATS and WARM must be integers" >&2; exit 1;; esac
case "$set_" in all|best) ;; *) echo "run.sh: SET must be all or best, got $set_" >&2; exit 1;; esac

# LAMMPS, mpirun and GNU time (tumbler's CPU share) as Debian packages,
# installed when missing (as the heavy tests do)
if ! command -v lmp > /dev/null 2>&1 || ! command -v mpirun > /dev/null 2>&1 || [ ! -x /usr/bin/time ]; then
    [ "$(id -u)" = 0 ] || { echo "run.sh: lmp, mpirun or /usr/bin/time missing: apt-get install lammps openmpi-bin time (as root)" >&2; exit 1; }
    echo "run.sh: installing lammps openmpi-bin time"
    export DEBIAN_FRONTEND=noninteractive
    apt-get -o DPkg::Lock::Timeout=300 install -y -q --no-install-recommends lammps openmpi-bin time > /dev/null 2>&1 ||
        { apt-get update -q > /dev/null 2>&1 &&
          apt-get -o DPkg::Lock::Timeout=300 install -y -q --no-install-recommends lammps openmpi-bin time > /dev/null; }
fi
[ -x "$tumbler" ] || sh "$top/scripts/build"
# --fixed-threads (binaries that have a thread governor, engine/threads.h):
# timed runs keep the threads they are given
fixed_of() { "$1" advance --help 2>/dev/null | grep -q -- --fixed-threads && echo --fixed-threads || :; }
fixed=$(fixed_of "$tumbler")

# the settled state: shared with bench/engine_rate.sh (one revolution)
name=$(basename "$scene" .scene)
settled="$top/bench/out/$name-settled"
out="$top/bench/out/lammps-$name"
mkdir -p "$top/bench/out"
if [ ! -d "$settled/checkpoints" ]; then
    rm -rf "$settled"
    "$tumbler" init "$scene" "$settled"
fi
"$tumbler" advance "$settled" --to-rev 1 --threads 2 | tail -n 1
rm -rf "$out"
mkdir -p "$out"
# the state with the run's dt and types in its header (docs/output.md, "Exporting a frame")
"$tumbler" export "$settled" --lammps "$out/state.data" > /dev/null
"$tumbler" info --json "$settled" > "$out/state.json"   # docs/json.md
dt=$(jq -r .dt "$out/state.json")
python3 "$here/state2data.py" "$settled/scene.ini" "$out/state.data" "$out"
n=$(jq -r .n "$out/state.json")

echo "machine: $(nproc) cores, $(sed -n 's/^model name[^:]*: //p' /proc/cpuinfo | head -n 1)"
echo "LAMMPS: $(lmp -h | sed -n 's/^Large-scale.*Simulator - //p' | head -n 1), $(mpirun --version | head -n 1)"
echo "scene: $scene, N = $n, dt = $dt, settled 1 revolution in tumbler, then $warm LAMMPS steps (untimed)"
echo "each figure: N * steps / LAMMPS Loop time, $steps steps, median of $repeats runs taken in turn"

lmp_run() {  # NP LOG vars...: one LAMMPS run of in.drum
    np=$1; log=$2; shift 2
    mpirun --allow-run-as-root -np "$np" lmp -in "$here/in.drum" -var here "$here" -var dir "$out" \
        -log "$log" -screen none -nocite "$@" < /dev/null > "$log.out" 2>&1 ||
        { echo "run.sh: LAMMPS failed, see $log and $log.out:" >&2; tail -n 5 "$log" >&2; exit 3; }
}

# name, cores, pair style, in.drum variables
configs="$out/configs"
if [ "$set_" = all ]; then
    cat > "$configs" <<'EOF'
granular-base 1 granular
granular-bin-cutoff 1 granular -var binsize 2.545
granular-bin-third 1 granular -var binsize 0.85
granular-every2 1 granular -var every 2
granular-every5-delay10 1 granular -var every 5 -var delay 10
granular-sort-off 1 granular -var sort "0 0.0"
granular-sort-100 1 granular -var sort "100 0.0"
granular-newton-off 1 granular -var newton off
granular-skin0.2 1 granular -var skin 0.2
granular-skin0.5 1 granular -var skin 0.5
hooke-base 1 hooke
granular-base 2 granular
granular-newton-off 2 granular -var newton off
granular-every2 2 granular -var every 2
hooke-base 2 hooke
tumbler 1 tumbler
tumbler 2 tumbler
EOF
else
    # the settings that came out ahead in the full sweep (docs/performance.md)
    printf '%s\n' "granular-base 1 granular" "granular-sort-100 1 granular -var sort \"100 0.0\"" \
        "granular-every2 1 granular -var every 2" "granular-base 2 granular" \
        "granular-sort-100 2 granular -var sort \"100 0.0\"" "granular-every2 2 granular -var every 2" \
        "granular-newton-off 2 granular -var newton off" "tumbler 1 tumbler" "tumbler 2 tumbler" > "$configs"
fi

# the warm-up of each pair style in use, from the tumbler state (untimed)
for pair in $(awk '$3 != "tumbler" {print $3}' "$configs" | sort -u); do
    lmp_run 2 "$out/warm_$pair.log" -var pair "$pair" -var steps "$warm" -var write "warm_$pair"
done

rate_of() {  # LOG: particle-steps/s, CPU use, neighbour builds, dangerous builds
    awk '/^Loop time of/ {t = $4; s = $9; a = $12}
         /% CPU use with/ {c = $1}
         /^Neighbor list builds/ {b = $5}
         /^Dangerous builds/ {d = $4}
         END {if (t > 0) printf "%.4g %s %s %s\n", a * s / t, c, b, d; else print "failed"}' "$1"
}

median_of() {  # CONFIG CORES [COLUMN]: the median rate of that configuration; COLUMN
               # cpu: of each run's rate divided by its share of CPU time
    awk -v c="$1" -v p="$2" -v k="${3:-wall}" '$1 == c && $2 == p {
            n++; r[n] = k == "cpu" ? $3 / ($4 / 100) : $3}
        END {for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (r[j] < r[i]) {t = r[i]; r[i] = r[j]; r[j] = t}
             print r[int((n + 1) / 2)]}' "$out/rates"
}

# REPEATS rounds, every configuration once per round, so that a change in
# the machine's load spreads over all of them
: > "$out/rates"
for r in $(seq "$repeats"); do
    while read -r cname np pair vars; do
        log="$out/$cname-np$np-r$r.log"
        if [ "$pair" = tumbler ]; then
            # tumbler from its own settled state (with its contact histories),
            # threads for cores; CPU share from /usr/bin/time as LAMMPS's
            rm -rf "$out/tumbler-run" && cp -r "$settled" "$out/tumbler-run"
            $quiet /usr/bin/time -f 'time %e %U %S' -o "$log.time" env OMP_WAIT_POLICY=passive \
                "$tumbler" advance "$out/tumbler-run" --steps "$steps" --threads "$np" $fixed --json > "$log" 2>&1 ||
                { echo "run.sh: tumbler failed, see $log" >&2; tail -n 5 "$log" >&2; exit 3; }
            # the closing record (docs/json.md): rate and list builds
            rb=$(grep '^{"format": "tumbler-advance"' "$log" | tail -n 1 | jq -r '"\(.particle_steps_per_second) \(.list_builds)"')
            awk -v np="$np" -v rb="$rb" 'BEGIN {split(rb, x, " "); getline t < "'"$log.time"'"; split(t, a, " ")
                      printf "tumbler %s %s %.1f%% %s 0\n", np, x[1], 100 * (a[3] + a[4]) / (a[2] * np), x[2]}' >> "$out/rates"
            continue
        fi
        eval "set -- $vars"
        $quiet mpirun --allow-run-as-root -np "$np" lmp -in "$here/in.drum" -var here "$here" \
            -var dir "$out" -log "$log" -screen none -nocite -var steps "$steps" \
            -var pair "$pair" -var data "warm_$pair" "$@" < /dev/null > "$log.out" 2>&1 ||
            { echo "run.sh: LAMMPS failed, see $log and $log.out" >&2; tail -n 5 "$log" >&2; exit 3; }
        echo "$cname $np $(rate_of "$log")" >> "$out/rates"
    done < "$configs"
done

echo "configuration, cores: median particle-steps/s [median of rate / CPU share], best run (runs; % CPU use; list builds; dangerous builds)"
while read -r cname np pair vars; do
    awk -v c="$cname" -v p="$np" -v m="$(median_of "$cname" "$np")" -v mc="$(median_of "$cname" "$np" cpu)" '
        $1 == c && $2 == p {r = r " " $3; u = u " " $4; b = b " " $5; d = d " " $6; if ($3 > x) x = $3}
        END {printf "%-24s %s: %.3g [%.3g] best %.3g (runs:%s; cpu:%s; builds:%s; dangerous:%s)\n", c, p, m, mc, x, r, u, b, d}' "$out/rates"
done < "$configs"
# the fastest by the median rate per CPU share: on a machine that is not
# quiet (CPU use below 100%) the wall-clock rate measures the load
for np in 1 2; do
    awk -v p="$np" '$2 == p && $1 != "tumbler" {print $1}' "$configs" | while read -r c; do
        echo "$(median_of "$c" "$np" cpu) $(median_of "$c" "$np") $c"
    done | sort -g | tail -n 1 |
        awk -v p="$np" '{printf "fastest on %s core(s): %s, %.3g particle-steps/s per CPU share (wall-clock median %.3g)\n", p, $3, $1, $2}'
done
# the ratio: tumbler's median against the fastest LAMMPS configuration's
for np in 1 2; do
    grep -q "^tumbler $np " "$configs" || continue
    best=$(awk -v p="$np" '$2 == p && $1 != "tumbler" {print $1}' "$configs" | while read -r c; do
        echo "$(median_of "$c" "$np") $c"; done | sort -g | tail -n 1)
    echo "$best $(median_of tumbler "$np")" | awk -v p="$np" '{
        printf "tumbler / LAMMPS on %s core(s): %.3g / %.3g (%s) = %.2f (wall-clock medians)\n", p, $3, $1, $2, $3 / $1}'
done
echo "where the time goes (granular-base, 1 core, last run; LAMMPS's breakdown):"
sed -n '/^Section |/,/^Other/p' "$out/granular-base-np1-r$repeats.log" | sed 's/^/  /'

# The check: the baseline's state after the warm-up and STEPS steps against
# tumbler's after as many steps from the same settled state: every particle's
# centre still inside the drum (overlaps with the soft wall reach 0.3 d, as
# in tumbler), and kinetic energies of the same order.
lam=$(awk '/^Step Atoms c_ke/ {getline; getline; print}' "$out/granular-base-np1-r$repeats.log")
chk="$out/tumbler-check"
rm -rf "$chk"
cp -r "$settled" "$chk"
"$tumbler" advance "$chk" --steps $((warm + steps)) --threads 2 | tail -n 1
"$tumbler" info "$chk" > "$chk.info"
"$tumbler" info --json "$chk" > "$chk.json"
tum=$(jq -r '.energy | "\(.kinetic) \(.rotational) \(.potential)"' "$chk.json")
R=$(awk '/^variable R equal/ {print $4}' "$out/drum.vars")
L=$(awk '/^variable L equal/ {print $4}' "$out/drum.vars")
dmax=$(awk '/^variable dmax equal/ {print $4}' "$out/drum.vars")
echo "$lam" | awk -v n="$n" -v R="$R" -v L="$L" -v h="$dmax" -v tum="$tum" -v s=$((warm + steps)) '{
    h = h / 2  # a particle is inside the drum while its centre is
    split(tum, t, " ")
    printf "check, %d steps after the settled state:\n", s
    printf "  LAMMPS : atoms %d, kinetic %.5g, rotational %.5g, m g y %.6g; max rho+a %.4f (R %g), min z-a %.4f, max z+a %.4f (L %g)\n", $2, $3, $4, $5, $6, R, $7, $8, L
    printf "  tumbler: atoms %d, kinetic %.5g, rotational %.5g, m g y %.6g\n", n, t[1], t[2], t[3]
    ok = ($2 == n) && ($6 < R + h) && ($7 > -h) && ($8 < L + h) &&
         ($3 > t[1] / 3) && ($3 < 3 * t[1]) && ($4 > t[2] / 3) && ($4 < 3 * t[2])
    if (ok) print "  check: ok (every particle'"'"'s centre inside the drum; energies within a factor 3 of tumbler'"'"'s)"
    else print "  check: FAILED (a particle outside the drum, or energies off by more than a factor 3)"
    exit ok ? 0 : 1}'
