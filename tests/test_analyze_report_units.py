"""report --length-mm: physical units beside the MD ones.

On a real tiny run (the 12-long, 16-wide demo drum at omega = 2, g = 5,
three revolutions) with --length-mm 4:
- the drum row gives L and D in mm (12 d = 48 mm, 16 d = 64 mm);
- the rotation rate is the paper's (seed paper, MODEL.md): omega / (2 pi
  T_MD) Hz with T_MD ~ 1e-2 sqrt(5 L_MD) s, "~ 7.1 omega / sqrt(L_MD) Hz":
  within the paper's 2-digit rounding (2 %) of 7.1 * 2 / 2 * 60 rpm; and
  the same number follows from g = 9.80665 m/s^2 exactly (0.1 %);
- the revolutions reached carry the drum time in s (3 revolutions);
- without the option the page has no "physical units" row; a bad value
  exits 1.
"""
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import analyze_common as ac  # noqa: E402
from analyze_common import WORK, analyze, check  # noqa: E402
import test_analyze_report_health as hr  # noqa: E402


def main():
    os.makedirs(WORK, exist_ok=True)
    rd = hr.make_run("urun")
    d = os.path.join(WORK, "rep")
    analyze("report", rd, "-o", d, "--length-mm", 4)
    page = open(os.path.join(d, "index.html")).read()
    drum = re.search(r"<tr><th>drum</th><td>(.*?)</td>", page).group(1)
    check("12 d (48 mm)" in drum and "16 d (64 mm)" in drum, "drum row: %r" % drum)
    m = re.search(r"\(([0-9.]+) rpm, a revolution in ([0-9.]+) s\)", drum)
    check(m, "no rpm in the drum row: %r" % drum)
    rpm, period = float(m.group(1)), float(m.group(2))
    paper = 7.1 * 2 / math.sqrt(4) * 60
    check(abs(rpm / paper - 1) < 0.02, "%g rpm, the paper's conversion gives %g" % (rpm, paper))
    exact = 2 / (2 * math.pi * math.sqrt(5 * 4e-3 / 9.80665)) * 60
    check(abs(rpm / exact - 1) < 1e-3, "%g rpm, g = 9.80665 m/s^2 gives %g" % (rpm, exact))
    check(abs(period * rpm / 60 - 1) < 2e-3, "a revolution in %g s at %g rpm" % (period, rpm))
    check("physical units" in page and "d = 4 mm" in page, "no physical units row")
    reached = re.search(r"<tr><th>revolutions reached</th><td>(.*?)</td>", page).group(1)
    m = re.search(r"; ([0-9.]+) s\)", reached)
    check(m and abs(float(m.group(1)) / (3 * 60 / exact) - 1) < 2e-3, "time reached: %r" % reached)

    d2 = os.path.join(WORK, "rep2")
    analyze("report", rd, "-o", d2)
    check("physical units" not in open(os.path.join(d2, "index.html")).read(), "units row without --length-mm")
    for bad in ("0", "-3", "x", "4mm"):
        analyze("report", rd, "-o", d2, "--length-mm", bad, status=1)
    print("test_analyze_report_units: %d checks passed" % ac.checks)


if __name__ == "__main__":
    main()
