#!/bin/sh
# Planted errors (issue 17): plants each error below in a scratch copy of the
# source tree, builds the tests there, runs them and reports, per error and
# test, whether the test caught it (failed) or not. Not a ctest test (it
# builds the tree once per error); run it by hand after a change to the
# contact law:
#   sh tests/mutation/planted_errors.sh [WORKDIR]
# WORKDIR (default: a new folder under ${TMPDIR:-/tmp}) receives the copy, its
# build and one log per run (a WORKDIR used before is rebuilt in full).
# TESTS="test_x test_y" picks the C tests (default: the eight that pin pair
# friction with spin, the histories and their resets, the lane kernel and
# ARKODE's rates and resets); ERRORS="a b" picks the errors; JOBS the
# build's -j (default 2). Result and command: docs/accuracy.md, "Planted
# errors: pair friction with spin".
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
tests=${TESTS:-"test_pair_spin_friction test_pair_angular_momentum test_wall_history_reset test_history_reset test_pair_lanes test_arkode_forces test_arkode_resets test_arkode_wall_leave"}
errors=${ERRORS:-"a b c d e f g i j k"}
jobs=${JOBS:-2}

describe() {
    case $1 in
    a) echo "rolling term with the mean radius for both spheres" ;;
    b) echo "torque on j with the wrong sign" ;;
    c) echo "a_i w_i - a_j w_j in the contact-point velocity" ;;
    d) echo "u projected on the tangent plane at each step" ;;
    e) echo "curved-wall history kept when the sphere leaves the wall" ;;
    f) echo "no reset of u at |u| > 0.1 (pairs and boundaries)" ;;
    g) echo "ARKODE: torque on j with the wrong sign" ;;
    i) echo "ARKODE: |u| > 0.1 not root-found (reset at the interval's end)" ;;
    j) echo "ARKODE: curved-wall history kept when the sphere leaves the wall" ;;
    k) echo "boundary torque with the wrong sign (Verlet and ARKODE)" ;;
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

# After the one-contact-law refactor each term of the contact law and its
# geometry lives in one place (contact.h, contact_geometry.h), used by the
# scalar path, the lane kernel, the boundaries and ARKODE; a plant there
# reaches them all. The boundary contact (wall.c) and the separation of a
# boundary history (wall.h) are Verlet's and ARKODE's alike (e, k). What
# still has a place of its own gets a plant per place: where the pair
# torques are applied (pair_contact.h's sums of a pair's j, b; arkode.c's rates, g) and
# ARKODE's root functions of the two resets (|u| > history_reset: i;
# leaving the curved wall: j).

plant_a() {
    # the rolling term, for forces.c, pair_lanes.c and arkode.c alike
    swap engine/physics/contact_geometry.h 'return v3_add(v3_scale(wi, ai), v3_scale(wj, aj));' \
        'return v3_add(v3_scale(wi, 0.5 * (ai + aj)), v3_scale(wj, 0.5 * (ai + aj)));'
}

plant_b() {
    # Verlet: the torque on a pair's j, added to its sums (pair_contact.h),
    # shared by the scalar path, the lane kernel and the pairs between two
    # threads' shares (ARKODE's sum: g)
    swap engine/physics/pair_contact.h 'q->t = v3_add(q->t, tb_pair_torque(a, o, 0));' \
        'q->t = v3_add(q->t, tb_pair_torque(-a, o, 0));'
}

plant_c() {
    swap engine/physics/contact_geometry.h 'return v3_add(v3_scale(wi, ai), v3_scale(wj, aj));' \
        'return v3_sub(v3_scale(wi, ai), v3_scale(wj, aj));'
}

plant_d() {
    # the history step of the contact law (pairs, lanes and boundaries)
    swap engine/physics/contact.h 'uu = v3_add(uu, v3_scale(vs, cp->dt));' \
        'uu = v3_add(uu, v3_scale(vs, cp->dt)); uu = tb_tangential(uu, n);'
}

plant_e() {
    # the separation reset of a boundary history (wall.h), for the curved
    # wall only (n = 0 when it does not touch; the plates' n is +-z): Verlet's
    # force pass and ARKODE's interval-end check alike (ARKODE's root: j)
    swap engine/physics/wall.h 'return !wg->touching && u ?' 'return !wg->touching && u && wg->g.n.z != 0.0 ?'
}

plant_f() {
    # the reset test of contact.h: Verlet's pairs, lanes and boundaries,
    # and ARKODE's interval-end resets (its root form: i)
    swap engine/physics/contact.h '{ return tb_history_margin(u, reset2) < 0.0; }' '{ (void)u; (void)reset2; return 0; }'
}

plant_g() {
    # the torque on j of ARKODE's pair contacts with the wrong sign (the
    # pair contact is pair_contact.h's, shared with Verlet; the torque on
    # each particle is applied where the rates are summed)
    swap engine/physics/arkode.c 'a->tq[j] = v3_add(a->tq[j], tb_pair_torque(0.5 * s->dcontact[j], &c, 0));' \
        'a->tq[j] = v3_add(a->tq[j], tb_pair_torque(-0.5 * s->dcontact[j], &c, 0));'
}

plant_i() {
    # ARKODE's root form of |u| > history_reset: not found inside the
    # interval (the interval-end reset of apply_resets still acts)
    swap engine/physics/arkode.c 'g[k] = tb_history_margin(u[k], reset2);' 'g[k] = 1.0 + 0.0 * tb_history_margin(u[k], reset2);'
}

plant_j() {
    # ARKODE's separation of the curved wall inside an interval: its root
    # (the gap of contact_geometry.h, which only ARKODE's root finding
    # uses); the interval-end check is wall.h's, shared with Verlet (e)
    swap engine/physics/contact_geometry.h 'if (b == TB_WALL_CURVED) return 0.5 * sc->diameter - sqrt(r.x * r.x + r.y * r.y) - a;' \
        'if (b == TB_WALL_CURVED) return 1.0;'
}

plant_k() {
    # the boundary torque of wall.c's boundary contact, Verlet's and
    # ARKODE's (which had a copy of its own, error h, until it called it)
    swap engine/physics/wall.c 'acc->torque = v3_add(acc->torque, tb_contact_torque(a, v3_cross(n, r.ft)));' \
        'acc->torque = v3_add(acc->torque, tb_contact_torque(-a, v3_cross(n, r.ft)));'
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
# the tree as it is now, uncommitted edits and new files included; with
# fresh time stamps (m), so that a WORKDIR used before rebuilds all of it
# rather than keep objects of the last error planted there
(cd "$src" && git ls-files -z --cached --others --exclude-standard | xargs -0 tar cf - 2>/dev/null) |
    (cd "$tree" && tar xmf -)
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
