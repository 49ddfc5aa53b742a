# The stress matrix (runs/stress/, docs/accuracy.md "Stress matrix"): every
# case is initialised with dt = auto and advanced for SPAN time units (the
# lattice falls into a bed, the drum drags it); each must end with all its
# particles, an energy residual and a largest overlap within the bounds
# below. The empty drum and the coincident particles must be refused by
# init with a clear message and nothing written. Prints the table of the
# docs (case, dt, particle-steps/s, residual, overlap, outcome):
#   TUMBLER=build/tumbler SRC=. WORK=/tmp/stress sh tests/heavy_stress_matrix.sh
. "$SRC/tests/lib.sh"

SPAN=${SPAN:-5.0}
# |residual| bound over the span for every running case: the residual of a
# stable run is a second-order integration error (the energy balance counts
# each contact's dissipation and its spring's change exactly:
# docs/accuracy.md), largest for the violent soft cases; an unstable one
# grows without bound (the forced case below passes 1 within 1200 steps).
RESIDUAL_MAX=0.2

# The overlap bound of a case: 1.5 times the overlap of a sphere of diameter
# d hitting the wall at the speed of a fall from rest (plus the initial
# speed 0.5) over a height h: delta / d = v sqrt(m / k_n) / d = v sqrt(d / k_n),
# v = sqrt(0.25 + 2 g h), g = 5; never above the blow-up guard's 0.9.
impact_bound() {
    awk -v kn="$1" -v d="$2" -v h="$3" 'BEGIN { b = 1.5 * sqrt(0.25 + 10 * h) * sqrt(d / kn);
        printf "%.3g", b < 0.9 ? b : 0.9 }'
}

echo "| case | N | dt (auto) | steps | particle-steps/s | energy residual | largest overlap | outcome |"
echo "|---|---|---|---|---|---|---|---|"

# run_case NAME OVERLAP_MAX [RESIDUAL_MAX [SCENE]]: the largest overlap
# (fraction of d_ij) allowed, from the case's physics (impact_bound); the
# residual bound if not RESIDUAL_MAX; the scene if not runs/stress/NAME.scene.
run_case() {
    name=$1 overlap_max=$2 residual_max=${3:-$RESIDUAL_MAX} scene=${4:-$SRC/runs/stress/$1.scene}
    dir="$WORK/$name"
    expect_status 0 "$TUMBLER" init "$scene" "$dir"
    [ -s "$WORK/err" ] && fail "$name: init warned: $(cat "$WORK/err")"
    "$TUMBLER" info "$dir" > "$WORK/info0"
    dt=$(sed -n 's/^dt: //p' "$WORK/info0")
    n0=$(sed -n 's/^N: \([0-9]*\).*/\1/p' "$WORK/info0")
    steps=$(awk -v s="$SPAN" -v dt="$dt" 'BEGIN { n = s / dt; print (n == int(n)) ? n : int(n) + 1 }')
    expect_status 0 "$TUMBLER" advance "$dir" --steps "$steps" --threads 2
    line=$(grep '^done:' "$WORK/out" || true)
    [ -n "$line" ] || { fail "$name: no closing line: $(cat "$WORK/err")"; return; }
    rate=$(echo "$line" | sed -n 's/.* \([0-9.e+-]*\) particle-steps\/s.*/\1/p')
    overlap=$(echo "$line" | sed -n 's/.*max overlap \([0-9.e+-]*\) d.*/\1/p')
    residual=$(echo "$line" | sed -n 's/.*energy residual \([0-9.e+-]*\) .*/\1/p')
    n1=$("$TUMBLER" info "$dir" | sed -n 's/^N: \([0-9]*\).*/\1/p')
    outcome=stable
    ok; [ "$n1" = "$n0" ] || { fail "$name: N changed from $n0 to $n1"; outcome="N $n0 -> $n1"; }
    ok; awk -v r="$residual" -v m="$residual_max" 'BEGIN { exit !(r <= m && -r <= m) }' ||
        { fail "$name: energy residual $residual beyond $residual_max"; outcome="residual"; }
    ok; awk -v o="$overlap" -v m="$overlap_max" 'BEGIN { exit !(o <= m) }' ||
        { fail "$name: largest overlap $overlap d beyond $overlap_max d"; outcome="overlap"; }
    printf '| %s | %s | %.4g | %s | %.3g | %s | %s d (bound %s) | %s |\n' "$name" "$n0" "$dt" \
        "$steps" "$rate" "$residual" "$overlap" "$overlap_max" "$outcome"
}

# refuse_case NAME PATTERN: init exits 2 with a message matching PATTERN
refuse_case() {
    name=$1 pattern=$2
    dir="$WORK/$name"
    expect_status 2 "$TUMBLER" init "$SRC/runs/stress/$name.scene" "$dir"
    ok; grep -q "$pattern" "$WORK/err" || fail "$name: message does not say '$pattern': $(cat "$WORK/err")"
    ok; [ ! -e "$dir" ] || fail "$name: init wrote $dir although it refused the scene"
    printf '| %s | | | | | | | refused: %s |\n' "$name" "$(sed 's/^tumbler: //; s/|/\\|/g' "$WORK/err")"
}

# lattice cases: the top of the lattice falls across the drum, h = D - d
ds=1.122462048
fall=$(awk -v d=$ds 'BEGIN { print 12 - d }')
run_case base "$(impact_bound 1000 $ds "$fall")"
run_case kn1e2 "$(impact_bound 100 $ds "$fall")"
run_case kn1e4 "$(impact_bound 1e4 $ds "$fall")"
run_case kn1e5 "$(impact_bound 1e5 $ds "$fall")"
run_case kn1e7 "$(impact_bound 1e7 $ds "$fall")"
for c in gamma0 overdamped mu0 mu1 omega0; do
    run_case $c "$(impact_bound 1000 $ds "$fall")"
done
# Centrifuging, the bed slides on the wall at up to omega R = 7.2: each wall
# history u grows by v^s dt a step and resets at 0.1, a cycle of a few steps
# only. The balance counts a reset's spring energy and the spring's change
# exactly, so the residual is second order even here (1.0e-3 over the span;
# it was 0.29, first order, when the sliding dissipation was counted as
# f_t . v^s dt): at dt/2 it falls by 4, which is what is asserted (a first-
# order bookkeeping error would halve it only).
bound=$(impact_bound 1000 $ds "$fall")
run_case centrifuge "$bound" 0.6
r1=$residual
dt_half=$(awk -v d="$dt" 'BEGIN { printf "%.17g", d / 2 }')
sed "s/^dt = auto/dt = $dt_half/" "$SRC/runs/stress/centrifuge.scene" > "$WORK/centrifuge-half.scene"
run_case centrifuge-half-dt "$bound" 0.6 "$WORK/centrifuge-half.scene"
ok; awk -v a="$r1" -v b="$residual" 'BEGIN { q = a / b; exit !(q > 3.2 && q < 5.0) }' ||
    fail "centrifuge: residual $r1 at dt, $residual at dt/2: not second order"
# one particle falling from y = -2 to the bottom at y = -6 + d/2
run_case single "$(impact_bound 1000 $ds "$(awk -v d=$ds 'BEGIN { print 4 - d / 2 }')")"
# the fcc bed at rest slumps: at most a fall over its height (y -5 .. 3.44)
run_case fill90 "$(impact_bound 1000 $ds 8.44)"
# the big spheres' weight, 625, rests on small ones (d = 0.5): a small one
# carrying a third of it overlaps 625 / 3 / k_n = 0.21, 0.42 of its diameter
run_case ratio10 0.6

# the overdamped case at t_c/30 (the accuracy bound, the old dt = auto):
# within the one-contact stability bound (init only warns) but beyond the
# 12-contact one, and it does blow up: the multi-contact bound is needed
dir="$WORK/overdamped-tc30"
sed 's/^dt = auto/dt = 0.00207/' "$SRC/runs/stress/overdamped.scene" > "$WORK/overdamped-tc30.scene"
expect_status 0 "$TUMBLER" init "$WORK/overdamped-tc30.scene" "$dir"
ok; grep -q "warning: .*beyond the stability bound .* of a particle held by 12 contacts" "$WORK/err" ||
    fail "overdamped at t_c/30: no 12-contact warning: $(cat "$WORK/err")"
expect_status 4 "$TUMBLER" advance "$dir" --steps 2500 --threads 2
printf '| overdamped, dt = t_c/30 = 0.00207 | 192 | 0.00207 | 2500 | | | | %s |\n' \
    "$(grep -o 'blow-up at step [0-9]*: [^(]*' "$WORK/err") (exit 4)"

# beyond the stability bound (init --force): the energy guard stops it
dir="$WORK/forced"
sed 's/^dt = auto/dt = 0.03/' "$SRC/runs/stress/base.scene" > "$WORK/forced.scene"
expect_status 0 "$TUMBLER" init --force "$WORK/forced.scene" "$dir"
expect_status 4 "$TUMBLER" advance "$dir" --steps 3000 --threads 2
ok; grep -q "blow-up at step [0-9]*: energy residual" "$WORK/err" ||
    fail "forced: the energy guard did not trip: $(cat "$WORK/err")"
printf '| base, dt = 0.03 (--force) | 192 | 0.03 | 3000 | | | | %s |\n' \
    "$(grep -o 'blow-up at step [0-9]*: energy residual [^(]*' "$WORK/err") (exit 4)"

refuse_case empty "empty drum"
refuse_case coincident "coincides with the one on line"
finish heavy_stress_matrix
