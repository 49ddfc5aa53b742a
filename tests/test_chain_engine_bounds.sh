# workflow/tumbler-chain against the real engine where the stand-in of
# test_chain_faults.sh cannot tell: a target beyond the engine's range. The
# scene's target may change during a run; set to 10^16 revolutions (beyond
# 2^53 steps) the engine used to overflow it to a step before the current
# one, say "nothing to do" and exit 0, and the chain logged "ok" at every
# call forever without advancing. Now the scene is refused (exit 2, naming
# [run] revolutions), the chain marks the run failed once and refuses later
# calls until `clear`; a sane target then advances again. Every call runs
# under `timeout` so that a hang fails.
. "$SRC/tests/lib.sh"

chain="$SRC/workflow/tumbler-chain"
last_field() { tail -n 1 "$1/chain.log" | sed -n "s/.* $2=\\([^ ]*\\).*/\\1/p"; }
set_target() { sed -i "s/^revolutions = .*/revolutions = $2/" "$1/scene.ini"; }
step() { _want=$1; shift; expect_status "$_want" timeout -k 5 120 "$chain" step "$run" --threads 1 "$@"; }

sed -e 's/^omega = .*/omega = 2.0/' -e 's/^length = .*/length = 12/' \
    -e 's/^revolutions = .*/revolutions = 1/' "$SRC/runs/demo.scene" > "$WORK/small.scene"
run="$WORK/run"
"$TUMBLER" init "$WORK/small.scene" "$run" > /dev/null
step0=$("$TUMBLER" info "$run" | sed -n 's/^step: //p')

# --- a target beyond the engine's range: failed, not ok
set_target "$run" 10000000000000000
step 4
ok; [ "$(last_field "$run" outcome)" = failed ] || fail "target 1e16: logged $(tail -n 1 "$run/chain.log")"
ok; [ "$(last_field "$run" engine)" = 2 ] || fail "target 1e16: engine status $(last_field "$run" engine), expected 2"
ok; grep -q "\[run\] revolutions" "$run/chain.failed" 2> /dev/null ||
    fail "chain.failed does not name [run] revolutions: $(cat "$run/chain.failed" 2> /dev/null)"
ok; ! grep -q "outcome=ok" "$run/chain.log" || fail "an out-of-range target was logged ok: $(cat "$run/chain.log")"
# the next call refuses the failed run; it does not try again or log ok
step 4
ok; [ "$(last_field "$run" outcome)" = refused ] || fail "second call logged $(tail -n 1 "$run/chain.log")"
ok; [ "$("$TUMBLER" info "$WORK/run" 2> /dev/null | sed -n 's/^step: //p')" = "" ] ||
    fail "info accepts the out-of-range scene"
set_target "$run" 1
ok; [ "$("$TUMBLER" info "$run" | sed -n 's/^step: //p')" = "$step0" ] || fail "the run moved while failed"

# --- cleared, with a sane target, it advances (the checkpoint was kept)
expect_status 0 "$chain" clear "$run"
step 0
ok; [ "$(last_field "$run" outcome)" = ok ] || fail "after clear: logged $(tail -n 1 "$run/chain.log")"
ok; "$TUMBLER" info "$run" | grep -q "^revolutions: 1 of 1$" || fail "after clear: $("$TUMBLER" info "$run")"

# --- --revs beyond the shell's integers is a usage error (it overflowed the
# chain's own arithmetic), and so is one beyond 2^53
step 1 --revs 99999999999999999999
step 1 --revs 9007199254740993

finish test_chain_engine_bounds
