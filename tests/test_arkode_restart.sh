# ARKODE through `tumbler advance` and its checkpoints: a restart continues
# deterministically from the checkpointed state and histories; against an
# uninterrupted run it differs only by the integrator's fresh step-size
# history, far below the drum's scale. Bad [run] keys are refused by name.
. "$SRC/tests/lib.sh"

cat > "$WORK/small.scene" <<'SCENE'
[drum]
length = 6
diameter = 10
omega = 0.2
gravity = 5
wall = rough
[contact]
kn = 1000
gamma_n = 5
kg = 500
[species s]
diameter = 1.122462048
gamma_s = 2
mu = 0.1
[fill]
lattice_density = 0.25
seed = 3
[run]
dt = 0.005
revolutions = 1
integrator = arkode
rtol = 1e-7
atol = 1e-9
SCENE

expect_status 0 "$TUMBLER" init "$WORK/small.scene" "$WORK/one"
cp -r "$WORK/one" "$WORK/chain"
expect_status 0 "$TUMBLER" advance "$WORK/one" --to-step 240
grep -q "energy residual" "$WORK/out" || fail "no closing line: $(cat "$WORK/out")"
expect_status 0 "$TUMBLER" advance "$WORK/chain" --to-step 120
cp -r "$WORK/chain" "$WORK/again"
expect_status 0 "$TUMBLER" advance "$WORK/chain" --to-step 240
expect_status 0 "$TUMBLER" advance "$WORK/again" --to-step 240
ok; [ "$(state_hash "$WORK/chain")" = "$(state_hash "$WORK/again")" ] ||
    fail "the same checkpoint continued two ways"
expect_status 0 "$TUMBLER" export "$WORK/one" --csv "$WORK/one.csv"
expect_status 0 "$TUMBLER" export "$WORK/chain" --csv "$WORK/chain.csv"
ok
/usr/bin/python3 - "$WORK/one.csv" "$WORK/chain.csv" <<'PY' || fail "restart drifted (above)"
import sys, numpy as np
a, b = (np.genfromtxt(f, delimiter=",", skip_header=1)[:, 2:5] for f in sys.argv[1:])
d = np.abs(a - b).max()
print("largest position difference, uninterrupted vs restarted: %.3g" % d)
# not bit-identical (fresh step size), but at the level of the tolerance
sys.exit(0 if 0 < d < 1e-4 else 1)
PY

sed 's/^integrator = arkode/integrator = rk4/' "$WORK/small.scene" > "$WORK/bad1.scene"
expect_status 2 "$TUMBLER" init "$WORK/bad1.scene" "$WORK/bad1"
grep -q "integrator.*verlet or arkode" "$WORK/err" || fail "bad integrator: $(cat "$WORK/err")"
sed 's/^rtol = .*/rtol = 0/' "$WORK/small.scene" > "$WORK/bad2.scene"
expect_status 2 "$TUMBLER" init "$WORK/bad2.scene" "$WORK/bad2"
grep -q "rtol.*must be > 0" "$WORK/err" || fail "bad rtol: $(cat "$WORK/err")"
finish test_arkode_restart
