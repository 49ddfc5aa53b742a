# Step arithmetic out of range, through the real CLI: a step target or count
# beyond the largest step (2^53, docs/scene.md "Bounds") is a usage error
# (exit 1) that names the option and the bound and writes nothing; a scene
# that implies an impossible run (a revolution beyond 2^53 steps, a target or
# a settling beyond it, particles wider than the drum or with no finite mass,
# a neighbour grid beyond 2^28 cells) is bad input (exit 2) naming the key;
# the particles file must be a regular file of bounded lines. Every call runs
# under `timeout`: the old arithmetic hung (an overflowed revolution end made
# the revolution count walk 2^63 steps), so a hang must fail, not block.
. "$SRC/tests/lib.sh"

# timed CODE CMD...: expect_status under a timeout (a hang exits 124 or 137)
timed() { _w=$1; shift; expect_status "$_w" timeout -k 5 60 "$@"; }
says() { grep -q -e "$1" "$WORK/err" || fail "$2: no '$1' in: $(cat "$WORK/err")"; ok; }
# capped CODE CMD...: timed, with the address space capped at 4 GB where the
# binary allows it (not under AddressSanitizer, which maps terabytes), so a
# reader that grows without bound fails here instead of taking the machine
capped() {
    if grep -q __asan_init "$TUMBLER" 2> /dev/null; then timed "$@"
    else _w=$1; shift; expect_status "$_w" sh -c 'ulimit -v 4000000; exec timeout -k 5 60 "$@"' sh "$@"; fi
}
ckpts() { ls "$1/checkpoints" | wc -l | tr -d ' '; }

# a small drum (the demo's, 12 long) for the runs
sed -e 's/^length = .*/length = 12/' "$SRC/runs/demo.scene" > "$WORK/small.scene"
run="$WORK/run"
timed 0 "$TUMBLER" init "$WORK/small.scene" "$run"
timed 0 "$TUMBLER" advance "$run" --steps 5
hash0=$(state_hash "$run")

# --- targets beyond 2^53 steps: exit 1, named, nothing written (they were
# "nothing to do", exit 0: the overflowed target lay before the current step)
for req in "--to-rev 1000000000000000" "--to-rev 9223372036854775807" \
           "--revs 9223372036854775807" "--steps 9223372036854775807" \
           "--steps 9007199254740992" "--to-step 9007199254740993"; do
    timed 1 "$TUMBLER" advance "$run" $req
    says "${req% *}" "$req"
    says "9007199254740992 (2^53)" "$req: the bound"
    ok; ! grep -q "nothing to do" "$WORK/out" || fail "$req: 'nothing to do': $(cat "$WORK/out")"
done
# not integers at all: a usage error too (as before)
timed 1 "$TUMBLER" advance "$run" --to-rev 1e15
timed 1 "$TUMBLER" advance "$run" --steps 99999999999999999999
ok; [ "$(ckpts "$run")" = 2 ] || fail "a refused request wrote a checkpoint: $(ls "$run/checkpoints")"
ok; [ "$(state_hash "$run")" = "$hash0" ] || fail "a refused request changed the state"
# an in-range request still runs
timed 0 "$TUMBLER" advance "$run" --steps 3
grep -q "^step: 8$" "$WORK/out" 2> /dev/null || "$TUMBLER" info "$run" | grep -q "^step: 8$" ||
    fail "--steps 3 from step 5 did not end at step 8"
ok

# --- scenes that imply an impossible run: exit 2 naming the key, no run folder
# scene_with NAME SED-EXPR...: the small scene edited
scene_with() {
    _n=$1; shift
    cp "$WORK/small.scene" "$WORK/$_n.scene"
    for _x in "$@"; do sed -i -e "$_x" "$WORK/$_n.scene"; done
}
refused() {   # refused NAME KEY TEXT: init of NAME.scene exits 2 naming KEY
    capped 2 "$TUMBLER" init "$WORK/$1.scene" "$WORK/never-$1"
    says "$1.scene:[0-9]*: $2" "$1"
    says "$3" "$1"
    ok; [ ! -e "$WORK/never-$1" ] || fail "$1: a refused scene created its run folder"
}
# a revolution of 3e303 steps (omega = 1e-300): it overflowed to a negative
# end step, and info/advance then hung (and advance ignored SIGTERM)
scene_with omega 's/^omega = .*/omega = 1e-300/'
refused omega "\[drum\] omega" "more than the largest step"
# a drum turning more than once a step
scene_with fast 's/^omega = .*/omega = 1e6/'
refused fast "\[drum\] omega" "shorter than one step"
# dt = auto from a tiny species: 5e30 steps a revolution
scene_with tiny 's/^diameter = 1.122462048 .*/diameter = 1e-9/' 's/^spread = 0.2/spread = 0/'
refused tiny "\[drum\] omega" "(auto)"
# the target: 1e15 revolutions of ~15000 steps
scene_with revs 's/^revolutions = .*/revolutions = 1000000000000000/'
refused revs "\[run\] revolutions" "beyond the largest step"
# the settling growth over 1e300 time units
scene_with grow 's/^grow_time = .*/grow_time = 1e300/'
refused grow "\[fill\] grow_time" "more than the largest step"
# a species of diameter 1e103: its mass overflowed to inf, the species
# counts to 2^63, and init hung walking them (drum big enough for a site)
cat > "$WORK/huge.scene" << 'EOF'
[drum]
length = 3e103
diameter = 3e103
omega = 0.2
gravity = 5
[contact]
kn = 1000
gamma_n = 5
kg = 500
[species b]
diameter = 1e103
spread = 0
gamma_s = 10
mu = 0.5
[fill]
lattice_density = 1e-306
seed = 1
[run]
dt = 0.001
revolutions = 6
[output]
slice_width = 1e98
EOF
refused huge "\[species b\] diameter" "must be within"
scene_with wide 's/^diameter = 16/diameter = 2/'
refused wide "\[species b\] diameter" "wider than the drum"
# a drum 1e5 across for particles of 2.2: ~1e10 neighbour cells (the count
# overflowed int and the grid asked for tens of GB)
printf 's,1,0,0,1,0,0,0,0,0,0\ns,1,0,2,1,0,0,0,0,0,0\n' > "$WORK/two.csv"
scene_with grid 's/^diameter = 16/diameter = 1e5/' 's/^lattice_density.*/particles = two.csv/' \
    '/^initial_speed/d' '/^grow_time/d'
refused grid "\[drum\] diameter" "neighbour grid"

# --- the particles file: a regular file, bounded lines ([fill] particles)
# /dev/zero: one endless line, read until memory ran out
scene_with zero 's|^lattice_density.*|particles = /dev/zero|' '/^initial_speed/d' '/^grow_time/d'
capped 2 "$TUMBLER" init "$WORK/zero.scene" "$WORK/never-zero"
says "/dev/zero: \[fill\] particles: not a regular file" "/dev/zero"
ok; [ ! -e "$WORK/never-zero" ] || fail "/dev/zero: a refused scene created its run folder"
# a folder
mkdir -p "$WORK/adir"
scene_with dir 's|^lattice_density.*|particles = adir|' '/^initial_speed/d' '/^grow_time/d'
timed 2 "$TUMBLER" init "$WORK/dir.scene" "$WORK/never-dir"
says "adir: \[fill\] particles: not a regular file" "a folder"
# a line beyond 4096 bytes, named by file and line
{ echo "species,d,x,y,z,vx,vy,vz,wx,wy,wz"; echo "s,1,0,0,1,0,0,0,0,0,0"
  printf '#%5000s\n' x; echo "s,1,0,2,1,0,0,0,0,0,0"; } > "$WORK/long.csv"
scene_with long 's|^lattice_density.*|particles = long.csv|' '/^initial_speed/d' '/^grow_time/d'
timed 2 "$TUMBLER" init "$WORK/long.scene" "$WORK/never-long"
says "long.csv:3: line longer than 4096 bytes" "a long line"
# the same file with the line cut to size is accepted (the bound is the line)
{ echo "species,d,x,y,z,vx,vy,vz,wx,wy,wz"; echo "s,1,0,0,1,0,0,0,0,0,0"
  printf '#%4000s\n' x; echo "s,1,0,2,1,0,0,0,0,0,0"; } > "$WORK/long.csv"
timed 0 "$TUMBLER" init "$WORK/long.scene" "$WORK/long-ok"
grep -q "^N: 2 " "$WORK/out" || fail "the 4000-byte comment file: $(cat "$WORK/out")"
ok

finish test_step_bounds
