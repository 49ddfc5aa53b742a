"""The CSV tables tumbler-analyze writes (radial, profiles, render's axial,
bands): comment lines start with #, one header line of names with [units],
then the rows."""
import sys


def table(path):
    """Rows as dicts of strings keyed by column name without unit."""
    header, rows = None, []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            cells = line.strip().split(",")
            if header is None:
                header = [c.split(" [")[0] for c in cells]
                continue
            rows.append(dict(zip(header, cells)))
    return rows


def read(path, tool):
    """A table of numbers per slice: (species names, rows as dicts of floats)."""
    rows = [{k: float(v) for k, v in r.items()} for r in table(path)]
    if not rows:
        sys.exit(f"{tool}: {path}: no slices")
    return [k[4:] for k in rows[0] if k.startswith("phi_")], rows
