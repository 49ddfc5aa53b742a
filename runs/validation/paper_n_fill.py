#!/usr/bin/env python3
"""A fill CSV with the paper's particle count, for the D = 30 sensitivity runs
(docs/validation.md "Sensitivity runs at D = 30").

The lattice fill of run A's cross-section gives 5.7 % more particles per unit
length than the paper's N (29 704 at L = 240, MODEL.md), and the lattice is
too coarse to hit it by changing the density (at L = 16: 2 080 sites at
rho = 0.25, 1 872 at 0.24). This takes a model run's state just after the
diameters have grown (`tumbler export --csv` of an early checkpoint) and
removes particles at random, each species in proportion to its count
(largest remainder), down to N_paper L / 240.

    paper_n_fill.py IN.csv OUT.csv --length 16 --seed K
"""
import argparse
import random
import sys

N_PAPER, L_PAPER = 29704, 240.0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("inp")
    ap.add_argument("out")
    ap.add_argument("--length", type=float, required=True, help="the drum's length L")
    ap.add_argument("--seed", type=int, required=True, help="seeds which particles go")
    a = ap.parse_args()
    header, rows = None, []
    with open(a.inp) as f:
        for line in f:
            if not line.strip() or line.startswith("#"):
                continue
            if header is None and line.startswith("species"):
                header = line
                continue
            rows.append(line)
    target = round(N_PAPER * a.length / L_PAPER)
    if target >= len(rows):
        sys.exit("paper_n_fill.py: %s has %d particles, the paper's count is %d: nothing to remove"
                 % (a.inp, len(rows), target))
    by_species = {}
    for k, r in enumerate(rows):
        by_species.setdefault(r.split(",", 1)[0], []).append(k)
    names = sorted(by_species)
    # each species keeps its share of the count (largest remainder, ties by name)
    exact = {s: len(by_species[s]) * target / len(rows) for s in names}
    keep = {s: int(exact[s]) for s in names}
    for s in sorted(names, key=lambda s: (-(exact[s] - keep[s]), s))[: target - sum(keep.values())]:
        keep[s] += 1
    rng = random.Random(a.seed)
    kept = set()
    for s in names:
        kept.update(rng.sample(by_species[s], keep[s]))
    with open(a.out, "w") as f:
        f.write("# %s thinned to the paper's count %d (of %d; seed %d): %s\n"
                % (a.inp.rsplit("/", 1)[-1], target, len(rows), a.seed,
                   ", ".join("%s %d of %d" % (s, keep[s], len(by_species[s])) for s in names)))
        if header:
            f.write(header)
        f.writelines(rows[k] for k in sorted(kept))
    print("%s: %d of %d particles (%s)" % (a.out, target, len(rows),
                                          ", ".join("%s %d" % (s, keep[s]) for s in names)))


if __name__ == "__main__":
    main()
