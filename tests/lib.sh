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

# expect_err TEXT...: each TEXT appears in the last expect_status's stderr
expect_err() {
    for _t in "$@"; do
        ok
        grep -qF -- "$_t" "$WORK/err" || fail "stderr lacks '$_t': $(cat "$WORK/err")"
    done
}

# wait_stopped PID: waits until PID is stopped (TUMBLER_FAULT=NAME:K:stop)
# or gone; returns 1 if it ended instead
wait_stopped() {
    while kill -0 "$1" 2> /dev/null; do
        [ "$(sed 's/.*) //' "/proc/$1/stat" | cut -c1)" = T ] && return 0
        sleep 0.05
    done
    return 1
}
