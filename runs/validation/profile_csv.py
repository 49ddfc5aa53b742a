"""The CSV tables tumbler-analyze writes (radial, profiles): comment lines
start with #, one header line of names with [units], then numbers."""
import sys


def read(path, tool):
    """(species names, rows as dicts keyed by column name without unit)."""
    header, rows = None, []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            cells = line.strip().split(",")
            if header is None:
                header = [c.split(" [")[0] for c in cells]
                continue
            rows.append(dict(zip(header, map(float, cells))))
    if not rows:
        sys.exit(f"{tool}: {path}: no slices")
    return [h[4:] for h in header if h.startswith("phi_")], rows
