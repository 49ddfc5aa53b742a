# --version on both binaries: the project version as CMakeLists.txt's
# project() says it, the git commit of the source tree (when it is a git
# checkout: what `git rev-parse` says, "-modified" allowed), and the library
# versions as Debian's own tools report them (h5dump for HDF5, pkg-config for
# zstd, PLplot, libpng, jansson); the engine's JSON records name the same
# build.
. "$SRC/tests/lib.sh"

analyze="$(dirname "$TUMBLER")/analysis/tumbler-analyze"
version=$(sed -n 's/^project(tumbler VERSION \([0-9.]*\) .*/\1/p' "$SRC/CMakeLists.txt")
commit=unknown
if command -v git > /dev/null && c=$(git -C "$SRC" rev-parse --short=12 HEAD 2> /dev/null); then commit=$c; fi
h5=$(h5dump --version | sed -n 's/.*Version \([0-9.]*\).*/\1/p')
pc() { pkg-config --modversion "$1" 2> /dev/null || echo "?"; }

# first_line NAME OUTPUT: "NAME VERSION (git COMMIT[-modified])", COMMIT
# HEAD, or (a build made before the last commits, not rebuilt since) a
# commit of HEAD's history
first_line() {
    _l=$(printf '%s\n' "$2" | head -n 1)
    _c=$(printf '%s\n' "$_l" | sed -n "s/^$1 $version (git \([0-9a-f]*\)\(-modified\)\{0,1\})\$/\1/p")
    ok; if [ -z "$_c" ] && [ "$_l" != "$1 $version (git unknown)" ]; then
        fail "$1 --version says '$_l'; expected '$1 $version (git $commit)'"
    elif [ "$commit" = unknown ]; then
        [ "$_l" = "$1 $version (git unknown)" ] || fail "$1 --version names a commit outside git: '$_l'"
    elif [ "$_c" != "$commit" ]; then
        if git -C "$SRC" merge-base --is-ancestor "$_c" HEAD 2> /dev/null && [ ${#_c} = 12 ]; then
            echo "note: $1 was built at $_c, before HEAD $commit: rebuild to check it names HEAD"
        else
            fail "$1 --version names commit '$_c', which is not HEAD $commit nor in its history"
        fi
    fi
}
has() { ok; printf '%s\n' "$1" | grep -qF -- "$2" || fail "--version lacks '$2': $1"; }

expect_status 0 "$TUMBLER" --version
out=$(cat "$WORK/out")
first_line tumbler "$out"
has "$out" "HDF5 $h5,"
has "$out" "zstd $(pc libzstd),"
has "$out" "SUNDIALS 6."
has "$out" "xxHash $(pc libxxhash),"

expect_status 0 "$analyze" --version
aout=$(cat "$WORK/out")
first_line tumbler-analyze "$aout"
has "$aout" "HDF5 $h5,"
has "$aout" "zstd $(pc libzstd),"
has "$aout" "PLplot $(pc plplot),"
has "$aout" "libpng $(pc libpng),"
has "$aout" "jansson $(pc jansson)"
# both binaries of one build name one commit
ok; [ "$(printf '%s\n' "$out" | head -n 1 | sed 's/^tumbler //')" = \
      "$(printf '%s\n' "$aout" | head -n 1 | sed 's/^tumbler-analyze //')" ] || fail "the two binaries name different builds"

# the JSON records name the same build
"$TUMBLER" init "$SRC/runs/demo.scene" "$WORK/run" > /dev/null
rec=$("$TUMBLER" info --json "$WORK/run")
build=$(printf '%s\n' "$rec" | /usr/bin/python3 -c 'import json, sys; e = json.load(sys.stdin)["engine"]; print("%s (git %s)" % (e["version"], e["commit"]))')
ok; [ "tumbler $build" = "$(printf '%s\n' "$out" | head -n 1)" ] || fail "info --json names $build"

finish test_version
