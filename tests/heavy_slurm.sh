# A real Slurm, one node on localhost (munged, slurmctld and slurmd started
# here, configured under WORK): `tumbler-chain slurm` drives a run through
# 1-minute jobs, each stopped cleanly by the USR1 that Slurm sends before the
# time limit and then submitting the next; a scancel in the middle stops the
# chain (the engine checkpoints on the TERM), submitting again goes on, and the
# run ends bit-identical to an uninterrupted one. Then a 3-member ensemble runs
# as a job array, every member bit-identical to its own uninterrupted run.
# Installs slurm-wlm and munge if missing (Debian). A Slurm that cannot run
# here fails the test, loudly, with the daemons' logs.
. "$SRC/tests/lib.sh"

chain="$SRC/workflow/tumbler-chain"
if [ "$(id -u)" != 0 ]; then
    echo "skipped: a private Slurm (slurmctld, slurmd, munged) needs root"
    exit 77
fi
die() { ok; fail "$*"; finish heavy_slurm; exit 1; }
logs() {
    for f in "$state/slurmctld.log" "$state/slurmd.log" /var/log/munge/munged.log; do
        [ -f "$f" ] && { echo "--- $f"; tail -n 30 "$f"; }
    done
    return 0
}

# munge's postinst (su munge -c mungekey) and munged run as the munge user:
# a root directory other users cannot enter (a chroot made by mktemp -d is
# 0700) breaks both, so say so rather than leave a dpkg error to decode
# (no real Debian is like that: the test is skipped, exit 77, saying why)
if ! runuser -u nobody -- /bin/true 2> "$WORK/runuser.err"; then
    echo "heavy_slurm: SKIPPED: user nobody cannot run /bin/true ($(stat -c '%A %U' /) on /): munge's postinst and munged need a root that other users can enter (chmod 755 /); $(cat "$WORK/runuser.err")"
    exit 77
fi

# --- install (the whole apt output goes to apt.log, shown in full on failure)
if ! command -v slurmctld > /dev/null || ! command -v slurmd > /dev/null || ! command -v sbatch > /dev/null ||
    ! command -v munged > /dev/null; then
    echo "installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    apt_install() { apt-get -o DPkg::Lock::Timeout=300 install -y -q --no-install-recommends slurm-wlm munge >> "$WORK/apt.log" 2>&1; }
    if ! apt_install && ! { apt-get update -q >> "$WORK/apt.log" 2>&1 && apt_install; }; then
        echo "--- $WORK/apt.log"
        cat "$WORK/apt.log"
        die "apt-get install slurm-wlm munge failed (its output is above)"
    fi
fi

# --- munge: the key, the daemon (reused if one answers here: pidof would
# also see a munged of another root, e.g. the host of a chroot)
munged_pid=''
if [ ! -s /etc/munge/munge.key ]; then
    mkdir -p /etc/munge
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 2> /dev/null
    chown munge:munge /etc/munge/munge.key
    chmod 0400 /etc/munge/munge.key
fi
if ! munge -n 2> /dev/null | unmunge > /dev/null 2>&1; then
    mkdir -p /run/munge /var/lib/munge /var/log/munge
    chown munge:munge /run/munge /var/lib/munge /var/log/munge
    runuser -u munge -- munged > "$WORK/munged.out" 2>&1 ||
        die "munged did not start: $(cat "$WORK/munged.out"; tail -n 5 /var/log/munge/munged.log)"
    munged_pid=$(cat /run/munge/munged.pid)
fi
munge -n | unmunge > /dev/null 2>&1 || die "munge does not work: $(munge -n 2>&1 | unmunge 2>&1)"

# --- slurm.conf for one node; sockets live in the spool, and a socket path
# has at most 107 characters, so a deep WORK gets a spool under /tmp; the
# controller's address is given, as a bare chroot has no /etc/hosts
state="$WORK/slurm"
if [ ${#state} -gt 50 ]; then state=$(mktemp -d /tmp/tumbler-slurm.XXXXXX); fi
mkdir -p "$state/ctld" "$state/spool"
export SLURM_CONF="$state/slurm.conf"
cat > "$SLURM_CONF" << EOF
ClusterName=tumblertest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/spool
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=2,bf_interval=2
KillWait=10
MinJobAge=30
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=$(free -m | awk '/^Mem:/ { print $2 }') State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
# slurmd always loads a cgroup plugin, and "autodetect" fails where nothing is
# mounted on /sys/fs/cgroup (a chroot); the v1 plugin loads without touching
# it, and nothing here uses cgroups (proctrack/linuxproc, task/none)
echo "CgroupPlugin=cgroup/v1" > "$state/cgroup.conf"

ctld_pid='' slurmd_pid=''
cleanup() {
    scancel -u root 2> /dev/null || :
    sleep 1
    for p in $slurmd_pid $ctld_pid $munged_pid; do kill "$p" 2> /dev/null || :; done
    # slurmctld saves its state as it stops: removing the folder before it has
    # gone fails (and leaves the folder); munged is not our child, so poll it
    for p in $slurmd_pid $ctld_pid; do wait "$p" 2> /dev/null || :; done
    n=0
    while [ -n "$munged_pid" ] && kill -0 "$munged_pid" 2> /dev/null && [ $n -lt 10 ]; do sleep 1; n=$((n + 1)); done
    case $state in /tmp/tumbler-slurm.*) rm -rf "$state" ;; esac
}
trap cleanup EXIT
trap 'exit 1' INT TERM
slurmctld -D -c > "$WORK/slurmctld.out" 2>&1 &
ctld_pid=$!
sleep 1
slurmd -D -N localhost > "$WORK/slurmd.out" 2>&1 &
slurmd_pid=$!
n=0
until sinfo -h -o %t 2> /dev/null | grep -q '^idle'; do
    n=$((n + 1))
    [ $n -lt 30 ] || die "Slurm did not come up: sinfo: $(sinfo 2>&1); $(cat "$WORK/slurmctld.out" "$WORK/slurmd.out"); $(logs)"
    sleep 1
done
echo "Slurm is up: $(sinfo -h -o '%P %a %D %t %N')"

name_of() { printf 'tumbler-%s-%s' "$(basename "$1")" "$(printf '%s' "$1" | cksum | cut -d ' ' -f 1)"; }
queued() { squeue -h -o '%i %j %T' | awk -v n="$1" '$2 == n || index($2, n "-") == 1'; }
revs() { "$TUMBLER" info "$1" 2> /dev/null | sed -n 's/^revolutions: //p'; }
# wait_for SECONDS CONDITION...: polls CONDITION every 2 s; false on time-out
wait_for() {
    _limit=$(($(date +%s) + $1)); shift
    until "$@"; do
        [ "$(date +%s)" -lt $_limit ] || return 1
        sleep 2
    done
}
# wait_moving SECONDS CONDITION...: the same, but the time-out runs from the
# last change of the run's revolutions: on a loaded machine the chain is slow
# (600 revolutions took 10 minutes with 2 cores at load 14), a broken one stalls
wait_moving() {
    _quiet=$1; shift
    _limit=$(($(date +%s) + _quiet))
    _seen=$(revs "$run")
    until "$@"; do
        _now=$(revs "$run")
        if [ "$_now" != "$_seen" ]; then _seen=$_now; _limit=$(($(date +%s) + _quiet)); fi
        [ "$(date +%s)" -lt $_limit ] || return 1
        sleep 2
    done
}

# --- one run: 1-minute jobs, USR1 @ 20 s before the limit
target=600   # enough work that the chain needs 4+ one-minute jobs even on a fast machine
sed -e 's/^omega = .*/omega = 2.0/' -e "s/^revolutions = .*/revolutions = $target/" \
    "$SRC/runs/demo.scene" > "$WORK/small.scene"
run="$WORK/run"
"$TUMBLER" init "$WORK/small.scene" "$run" > /dev/null
cp -r "$run" "$WORK/ref"
"$TUMBLER" advance "$WORK/ref" --to-rev $target --threads 1 > "$WORK/ref.out" 2>&1 &
ref_pid=$!
name=$(realpath "$run")
name=$(name_of "$name")
t0=$(date +%s)
expect_status 0 "$chain" slurm "$run" --margin 20 --threads 1 -- --time=1
cat "$WORK/out"

# the second link, once its engine runs, is cancelled
second_running() {
    [ "$(find "$run/slurm" -name 'job-*.out' | wc -l)" -ge 2 ] &&
        grep -q 'engine=[1-9]' "$run/chain.running" 2> /dev/null
}
wait_for 180 second_running || die "no second job ran its engine: $(queued "$name"); $(tail -n 5 "$run"/slurm/job-*.out); $(logs)"
sleep 3
job=$(queued "$name" | awk '$3 == "RUNNING" { print $1 }')
ok; [ -n "$job" ] || fail "no running job to cancel: $(queued "$name")"
echo "cancelling job $job at $(revs "$run") revolutions, $(($(date +%s) - t0)) s in"
scancel "$job"
nothing_queued() { [ -z "$(queued "$name")" ]; }
wait_for 60 nothing_queued || fail "the chain went on after scancel: $(queued "$name")"
sleep 4
ok; nothing_queued || fail "a link was submitted after scancel: $(queued "$name")"
ok; grep -q 'chain stops' "$run/slurm/job-$job.out" || fail "the cancelled job did not stop the chain: $(cat "$run/slurm/job-$job.out")"
ok; [ "$(tail -n 1 "$run/chain.log" | sed -n 's/.* outcome=\([^ ]*\).*/\1/p')" = stopped ] ||
    fail "the cancelled step did not stop cleanly: $(tail -n 1 "$run/chain.log")"
at=$(revs "$run")
ok; [ "$at" != "$target of $target" ] || fail "the run reached its target before the scancel: nothing was tested"
echo "after scancel: $at"

# submitting again goes on to the target
expect_status 0 "$chain" slurm "$run" --margin 20 --threads 1 -- --time=1
expect_status 0 "$chain" slurm "$run" --margin 20 --threads 1 -- --time=1
grep -q "already queued" "$WORK/out" || fail "a second submission was not refused while the chain is queued"
ok
finished() { [ "$(revs "$run")" = "$target of $target" ] && nothing_queued; }
wait_moving 180 finished || die "the resubmitted chain stalled (no checkpoint for 180 s): $(revs "$run"); $(queued "$name"); $(tail -n 5 "$run"/slurm/job-*.out); $(logs)"
wait $ref_pid || fail "the reference run failed: $(cat "$WORK/ref.out")"
jobs=$(find "$run/slurm" -name 'job-*.out' | wc -l)
usr1=$(grep -c ' outcome=stopped ' "$run/chain.log") || :
echo "run: $jobs jobs, $usr1 clean stops, $(($(date +%s) - t0)) s; chain.log:"
cat "$run/chain.log"
ok; [ "$jobs" -ge 4 ] || fail "only $jobs jobs: the run did not need 3 or more"
ok; [ "$usr1" -ge 2 ] || fail "fewer than 2 clean stops (USR1 before the limit, and the scancel)"
ok; [ "$(state_hash "$run")" = "$(state_hash "$WORK/ref")" ] || fail "the Slurm chain's run differs from the uninterrupted one"
expect_status 0 "$chain" slurm "$run" --margin 20 -- --time=1
grep -q "nothing to submit" "$WORK/out" || fail "a run at its target was submitted again"
ok

# --- an ensemble: a job array, 2 links per member
sed -e 's/^omega = .*/omega = 2.0/' -e 's/^revolutions = .*/revolutions = 4/' \
    "$SRC/runs/demo.scene" > "$WORK/ens.scene"
expect_status 0 "$chain" ensemble "$WORK/ens.scene" "$WORK/ens" --seeds 1-3
ens=$(realpath "$WORK/ens")
ename=$(name_of "$ens")
t0=$(date +%s)
expect_status 0 "$chain" slurm "$WORK/ens" --revs 2 --threads 1 --margin 20 -- --time=1
cat "$WORK/out"
grep -q "tasks 0,1,2" "$WORK/out" || fail "not an array of 3 tasks: $(cat "$WORK/out")"
ok
members_done() {
    for k in 1 2 3; do [ "$(revs "$WORK/ens/seed-$k")" = "4 of 4" ] || return 1; done
    [ -z "$(queued "$ename")" ]
}
wait_for 240 members_done || fail "the ensemble did not finish: $(for k in 1 2 3; do revs "$WORK/ens/seed-$k"; done); $(queued "$ename"); $(logs)"
echo "ensemble: $(($(date +%s) - t0)) s"
for k in 1 2 3; do
    m="$WORK/ens/seed-$k"
    "$TUMBLER" init "$m/scene.ini" "$WORK/ref-$k" > /dev/null
    "$TUMBLER" advance "$WORK/ref-$k" --to-rev 4 --threads 1 > /dev/null
    ok; [ "$(state_hash "$m")" = "$(state_hash "$WORK/ref-$k")" ] || fail "member seed-$k differs from its uninterrupted run"
    ok; [ "$(grep -c ' outcome=ok ' "$m/chain.log")" = 2 ] || fail "seed-$k: not 2 links: $(cat "$m/chain.log")"
done
expect_status 0 "$chain" status "$WORK/ens"
cat "$WORK/out"
grep -q "^total  *12/12 " "$WORK/out" || fail "ensemble status: no total 12/12"
ok
finish heavy_slurm
