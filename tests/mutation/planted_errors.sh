#!/bin/sh
# Planted errors (issue 17): plants each error below in a scratch copy of the
# source tree, builds the tests there, runs them and reports, per error and
# test, whether the test caught it (failed) or not. Not a ctest test (it
# builds the tree once per error); run it by hand after a change to the
# contact law:
#   sh tests/mutation/planted_errors.sh [WORKDIR]
# WORKDIR (default: a new folder under ${TMPDIR:-/tmp}) receives the copy, its
# build and one log per run. TESTS="test_x test_y" picks the C tests (default:
# the three that pin pair friction with spin and the boundary histories);
# ERRORS="a b" picks the errors; JOBS the build's -j (default 2).
#
# Each error is one function plant_X below made of literal replacements
# (`swap FILE FROM TO`: every occurrence of the text FROM in FILE becomes TO).
# When the engine's code moves, update FILE and FROM there: a replacement
# whose FROM is not found is reported as "not applied", never as caught.
# The files an error changed are restored from a pristine copy before the
# next one (and rebuilt).
# Exit status: 0 when every planted error is caught by at least one test.
set -eu

src=$(cd "$(dirname "$0")/../.." && pwd)
work=${1:-$(mktemp -d "${TMPDIR:-/tmp}/tumbler-planted.XXXXXX")}
tests=${TESTS:-"test_pair_spin_friction test_pair_angular_momentum test_wall_history_reset"}
errors=${ERRORS:-"a b c d e f"}
jobs=${JOBS:-2}

describe() {
    case $1 in
    a) echo "rolling term with the mean radius for both spheres" ;;
    b) echo "torque on j with the wrong sign" ;;
    c) echo "a_i w_i - a_j w_j in the contact-point velocity" ;;
    d) echo "u projected on the tangent plane at each step" ;;
    e) echo "curved-wall history kept when the sphere leaves the wall" ;;
    f) echo "no reset of u at |u| > 0.1 (pairs and boundaries)" ;;
    esac
}

# swap FILE FROM TO: literal replacement in the copy; records a failure when
# FROM does not occur in FILE.
swap() {
    target=$tree/$1
    if [ ! -f "$target" ] || ! FROM=$2 perl -ne 'BEGIN { $n = 0 } $n++ if index($_, $ENV{FROM}) >= 0; END { exit($n ? 0 : 1) }' "$target"; then
        echo "  not applied: \"$2\" not found in $1" >&2
        applied=0
        return 0
    fi
    FROM=$2 TO=$3 perl -pi -e 's/\Q$ENV{FROM}\E/$ENV{TO}/g' "$target"
    echo "$1" >> "$work/touched"
}

# puts back the files the last error changed (with a new time stamp, so that
# the build recompiles them)
restore() {
    if [ -f "$work/touched" ]; then
        sort -u "$work/touched" | while read -r f; do cp "$work/pristine/$f" "$tree/$f"; done
        rm -f "$work/touched"
    fi
}

plant_a() {
    # the scalar pair kernel and the lane kernel's loader
    for f in engine/forces.c engine/pair_lanes.c; do
        swap $f 'double ai = 0.5 * s->dcontact[i], aj = 0.5 * s->dcontact[j];' \
            'double ai = 0.25 * (s->dcontact[i] + s->dcontact[j]), aj = ai;'
    done
}

plant_b() {
    # the torques are applied in the gather pass, shared by both kernels
    swap engine/forces.c 'tb_vec3 tnew = v3_sub(t, v3_scale(tk, ap));' \
        'tb_vec3 tnew = v3_sub(t, v3_scale(tk, mine ? ap : -ap));'
}

plant_c() {
    for f in engine/forces.c engine/pair_lanes.c; do
        swap $f 'v3_add(v3_scale(s->omega[i], ai), v3_scale(s->omega[j], aj))' \
            'v3_sub(v3_scale(s->omega[i], ai), v3_scale(s->omega[j], aj))'
        swap $f 'v3_add(v3_scale(s->omega_damp[i], ai), v3_scale(s->omega_damp[j], aj))' \
            'v3_sub(v3_scale(s->omega_damp[i], ai), v3_scale(s->omega_damp[j], aj))'
    done
}

plant_d() {
    # contact.h: the scalar kernel and the boundaries; then the lane kernel
    swap engine/contact.h 'tb_vec3 uu = v3_add(*u, v3_scale(vs, cp->dt));' \
        'tb_vec3 uu = v3_add(*u, v3_scale(vs, cp->dt)); uu = v3_sub(uu, v3_scale(n, v3_dot(uu, n)));'
    swap engine/pair_lanes.c 'double ux = L->ux[l] + vsx * dt, uy = L->uy[l] + vsy * dt, uz = L->uz[l] + vsz * dt;' \
        'double ux = L->ux[l] + vsx * dt, uy = L->uy[l] + vsy * dt, uz = L->uz[l] + vsz * dt; { double un_ = ux * nx + uy * ny + uz * nz; ux -= un_ * nx; uy -= un_ * ny; uz -= un_ * nz; }'
}

plant_e() {
    swap engine/wall.c 'reset_history(uw, cp->kg, &acc.diss);' '(void)uw;'
}

plant_f() {
    swap engine/contact.h 'if (v3_dot(uu, uu) > cp->reset2) {' 'if (0) {'
    swap engine/pair_lanes.c 'int reset = uu > reset2;' 'int reset = 0 * (uu > reset2);'
}

# run_tests LABEL: builds the tests in the copy and runs each; sets $row to
# one result per test (caught / passed / build failed).
run_tests() {
    row=""
    if ! cmake --build "$build" -j "$jobs" --target $tests > "$work/build-$1.log" 2>&1; then
        for t in $tests; do row="$row | build failed"; done
        return 0
    fi
    for t in $tests; do
        if SRC=$tree OMP_WAIT_POLICY=passive "$build/tests/$t" > "$work/$t-$1.log" 2>&1; then
            row="$row | passed"
        else
            row="$row | caught"
        fi
    done
}

echo "planted errors: copy and build in $work"
tree=$work/tree
build=$work/build
rm -rf "$tree" "$work/pristine" "$work/touched"
mkdir -p "$tree" "$work/pristine"
# the tree as it is now, uncommitted edits and new files included
(cd "$src" && git ls-files -z --cached --others --exclude-standard | xargs -0 tar cf - 2>/dev/null) |
    (cd "$tree" && tar xf -)
(cd "$tree" && tar cf - engine) | (cd "$work/pristine" && tar xf -)
cmake -S "$tree" -B "$build" -DCMAKE_BUILD_TYPE=Release > "$work/cmake.log" 2>&1 ||
    { cat "$work/cmake.log" >&2; exit 1; }

run_tests baseline
case $row in
*caught* | *failed*)
    echo "the unmodified tree fails its tests ($row |): see $work/*-baseline.log" >&2
    exit 1 ;;
esac

header="| error |"
rule="|---|"
for t in $tests; do header="$header $t |"; rule="$rule---|"; done
table="$header
$rule"
status=0
for e in $errors; do
    restore
    applied=1
    "plant_$e"
    if [ $applied = 0 ]; then
        line="| ($e) $(describe "$e") |"
        for t in $tests; do line="$line not applied |"; done
        status=1
    else
        run_tests "$e"
        line="| ($e) $(describe "$e")$row |"
        case $row in *caught*) ;; *) status=1 ;; esac
    fi
    echo "$line"
    table="$table
$line"
done
restore

echo
echo "$table"
exit $status
