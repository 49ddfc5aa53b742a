# Shared helpers for the shell tests (sourced). ctest sets TUMBLER, SRC, WORK.
set -eu
: "${TUMBLER:?set by ctest}" "${SRC:?set by ctest}" "${WORK:?set by ctest}"
rm -rf "$WORK"
mkdir -p "$WORK"
failures=0
checks=0

fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
ok() { checks=$((checks + 1)); }

# expect_status CODE CMD...: runs CMD, checks its exit status
expect_status() {
    _want=$1; shift
    set +e
    "$@" > "$WORK/out" 2> "$WORK/err"
    _got=$?
    set -e
    ok
    [ "$_got" = "$_want" ] || fail "'$*' exited $_got, expected $_want; stderr: $(cat "$WORK/err")"
}

state_hash() { "$TUMBLER" info "$1" | sed -n 's/^state-hash: //p'; }

finish() {
    echo "$1: $checks checks, $failures failed"
    echo "$((checks - failures)) passed, $failures failed"
    [ "$failures" = 0 ]
}
