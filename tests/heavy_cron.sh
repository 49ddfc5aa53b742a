# The crontab line that `tumbler-chain cron RUNDIR --every 1 --revs 1` prints,
# installed as printed in root's crontab, drives a small run of 3 revolutions
# to its target through real cron ticks (about 3 minutes), and the run ends
# bit-identical to an uninterrupted one. Installs Debian's cron if missing,
# starts the daemon if none runs (and stops the one it started), and saves
# and restores root's crontab.
. "$SRC/tests/lib.sh"

chain="$SRC/workflow/tumbler-chain"
if ! command -v cron > /dev/null || ! command -v crontab > /dev/null; then
    if [ "$(id -u)" != 0 ]; then
        echo "skipped: cron is not installed and installing it needs root"
        exit 77
    fi
    echo "installing cron"
    export DEBIAN_FRONTEND=noninteractive
    apt-get -o DPkg::Lock::Timeout=300 install -y -q --no-install-recommends cron > "$WORK/apt.log" 2>&1 ||
        { apt-get update -q > /dev/null 2>&1 && apt-get -o DPkg::Lock::Timeout=300 install -y -q --no-install-recommends cron > "$WORK/apt.log" 2>&1; } ||
        { cat "$WORK/apt.log"; fail "apt-get install cron failed"; finish heavy_cron; }
fi

# save the crontab, put it back at the end; stop the daemon this test started
saved="$WORK/crontab.saved"
had_crontab=0
if crontab -l > "$saved" 2> /dev/null; then had_crontab=1; fi
cron_pid=''
restore() {
    if [ $had_crontab = 1 ]; then crontab "$saved"; else crontab -r 2> /dev/null || :; fi
    if [ -n "$cron_pid" ]; then kill "$cron_pid" 2> /dev/null || :; fi
}
trap restore EXIT
trap 'exit 1' INT TERM
if ! pidof cron > /dev/null; then
    cron -f -L 15 > "$WORK/cron.daemon.log" 2>&1 &
    cron_pid=$!
    sleep 1
    kill -0 $cron_pid 2> /dev/null || { fail "cron did not start: $(cat "$WORK/cron.daemon.log")"; finish heavy_cron; }
fi

sed -e 's/^omega = .*/omega = 2.0/' -e 's/^revolutions = .*/revolutions = 3/' \
    "$SRC/runs/demo.scene" > "$WORK/small.scene"
run="$WORK/run"
"$TUMBLER" init "$WORK/small.scene" "$run" > /dev/null
"$TUMBLER" init "$WORK/small.scene" "$WORK/ref" > /dev/null
expect_status 0 "$TUMBLER" advance "$WORK/ref" --to-rev 3

line=$("$chain" cron "$run" --every 1 --revs 1)
echo "crontab line: $line"
{ [ $had_crontab = 0 ] || cat "$saved"; echo "$line"; } | crontab -
ok; crontab -l | grep -qxF "$line" || fail "the line is not in the crontab: $(crontab -l)"

# wait for the ticks: 3 revolutions, one a minute
start=$(date +%s)
revs=''
while [ $(($(date +%s) - start)) -lt 360 ]; do
    revs=$("$TUMBLER" info "$run" 2> /dev/null | sed -n 's/^revolutions: //p')
    [ "$revs" != "3 of 3" ] || break
    sleep 5
done
echo "after $(($(date +%s) - start)) s: $revs"
restore
trap - EXIT
ok; [ "$revs" = "3 of 3" ] || fail "cron did not bring the run to its target in 6 minutes (at: $revs); cron.log: $(cat "$run/cron.log" 2> /dev/null); daemon: $(cat "$WORK/cron.daemon.log" 2> /dev/null)"
ok; [ "$(state_hash "$run")" = "$(state_hash "$WORK/ref")" ] || fail "the cron-driven run differs from the uninterrupted one"
ok; [ "$(grep -c ' outcome=ok ' "$run/chain.log")" = 3 ] || fail "expected 3 advancing calls: $(cat "$run/chain.log")"
ok; grep -q "advanced to 3" "$run/cron.log" || fail "cron.log lacks the chain's messages: $(cat "$run/cron.log")"
restored=yes
if [ $had_crontab = 1 ]; then
    crontab -l | cmp -s - "$saved" || restored=no
elif crontab -l > /dev/null 2>&1; then
    restored=no
fi
ok; [ $restored = yes ] || fail "root's crontab was not restored: $(crontab -l 2>&1)"
finish heavy_cron
