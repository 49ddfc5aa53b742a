# The report of a real small run renders in headless Chromium (Debian
# `chromium`, installed if missing) with every image loaded; a copy of the
# report with one image missing, or cut short, must fail the same check.
#
# The page itself has no script. The check is a test-only wrapper,
# check.html, written next to index.html: it loads the page in an iframe
# and, once the page and its images have loaded, writes
# "IMAGES n BROKEN k src..." into its own DOM (an <img> is broken if it did
# not complete or has no natural width). Chromium prints that DOM with
# --dump-dom; --allow-file-access-from-files lets the wrapper read the
# iframe's document from file://. A screenshot of the page is kept in WORK.
. "$SRC/tests/lib.sh"

analyze="$(dirname "$TUMBLER")/analysis/tumbler-analyze"
if ! command -v chromium > /dev/null; then
    if [ "$(id -u)" != 0 ]; then
        echo "skipped: chromium is not installed and installing it needs root"
        exit 77
    fi
    echo "installing chromium"
    export DEBIAN_FRONTEND=noninteractive
    apt-get -o DPkg::Lock::Timeout=300 install -y -q --no-install-recommends chromium > "$WORK/apt.log" 2>&1 ||
        { apt-get update -q > /dev/null 2>&1 &&
          apt-get -o DPkg::Lock::Timeout=300 install -y -q --no-install-recommends chromium > "$WORK/apt.log" 2>&1; } ||
        { cat "$WORK/apt.log"; fail "apt-get install chromium failed"; finish heavy_report_browser; }
fi

# headless, no network, a fresh profile per call (as root: --no-sandbox)
browse() {
    _profile=$(mktemp -d "$WORK/profile.XXXXXX")
    timeout 180 chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
        --disable-background-networking --disable-component-update --disable-sync \
        --user-data-dir="$_profile" --allow-file-access-from-files --virtual-time-budget=20000 "$@" \
        2> "$WORK/chromium.err"
    _rc=$?
    rm -rf "$_profile"
    return $_rc
}

write_check_page() {
    cat > "$1/check.html" << 'EOF'
<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>image check</title></head><body>
<pre id="result">PENDING</pre>
<iframe id="page" src="index.html" style="width:1300px;height:3000px"></iframe>
<script>
document.getElementById("page").addEventListener("load", function () {
  var out = document.getElementById("result");
  try {
    var imgs = this.contentDocument.images, bad = [];
    for (var i = 0; i < imgs.length; i++)
      if (!imgs[i].complete || imgs[i].naturalWidth === 0) bad.push(imgs[i].getAttribute("src"));
    out.textContent = "IMAGES " + imgs.length + " BROKEN " + bad.length + " " + bad.join(" ");
  } catch (e) {
    out.textContent = "ERROR " + e;
  }
});
</script>
</body></html>
EOF
}

# "IMAGES n BROKEN k ..." from the wrapper, or what went wrong
image_check() {
    write_check_page "$1"
    browse --dump-dom "file://$1/check.html" > "$WORK/dom.html" || :
    sed -n 's/.*<pre id="result">\([^<]*\)<\/pre>.*/\1/p' "$WORK/dom.html"
}

# a real small run: the demo drum shortened to 12, omega 2, three revolutions,
# a profile and a frame every revolution
sed -e '/^\[output\]/,$d' -e 's/^length = 24$/length = 12/' -e 's/^omega = 0.2$/omega = 2/' "$SRC/runs/demo.scene" > "$WORK/s.scene"
printf '\n[output]\nprofile_every = 1\nframe_every = 1\n' >> "$WORK/s.scene"
"$TUMBLER" init "$WORK/s.scene" "$WORK/run" > "$WORK/init.log"
"$TUMBLER" advance "$WORK/run" --to-rev 3 --threads 1 > "$WORK/advance.log" 2>&1
expect_status 0 "$analyze" report "$WORK/run"
rep="$WORK/run/report"
[ -f "$rep/index.html" ] || fail "no $rep/index.html"
want=$(grep -o '<img ' "$rep/index.html" | wc -l)
[ "$want" -ge 6 ] || fail "the page has $want images, expected at least 6 (spacetime, profiles, radial, 3 surfaces)"
ok

got=$(image_check "$rep")
echo "report: $got (of $want <img> in the page)"
ok
[ "$got" = "IMAGES $want BROKEN 0 " ] || fail "in Chromium: '$got', expected 'IMAGES $want BROKEN 0'; $(tail -3 "$WORK/chromium.err")"

# the same check fails on copies with one image missing, or cut short before
# its size (a PNG cut after its header still shows, partly: Chromium counts
# it loaded, and so does this check)
cp -r "$rep" "$WORK/missing"
rm "$WORK/missing/spacetime.png"
got=$(image_check "$WORK/missing")
echo "one image missing: $got"
ok
[ "$got" = "IMAGES $want BROKEN 1 spacetime.png" ] || fail "one image missing: '$got', expected 'IMAGES $want BROKEN 1 spacetime.png'"
cp -r "$rep" "$WORK/cut"
head -c 20 "$rep/profiles.png" > "$WORK/cut/profiles.png"
got=$(image_check "$WORK/cut")
echo "one image cut short: $got"
ok
[ "$got" = "IMAGES $want BROKEN 1 profiles.png" ] || fail "one image cut short: '$got', expected 'IMAGES $want BROKEN 1 profiles.png'"

# a screenshot of the page, for a person to look at
browse --window-size=1300,4000 --screenshot="$WORK/report.png" "file://$rep/index.html" > /dev/null || :
ok
[ -s "$WORK/report.png" ] || fail "no screenshot: $(tail -3 "$WORK/chromium.err")"
echo "screenshot: $WORK/report.png"

finish heavy_report_browser
