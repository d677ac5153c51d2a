#!/usr/bin/env python3
"""Writes a RAYS.csv of N rays for the memory tests: a block of 4096 rays with origins
uniform in a box (default: inside the Cornell box, -1..1 x 0..2 x -1..1), directions
uniform on the sphere, tmin 0, tmax inf, repeated up to N rays (the tests measure
memory against the number of rays, so repeats serve as well as new rays, and writing
10 million lines takes seconds). Deterministic for a seed.

  gen_ray_file.py N OUT [--seed S] [--lo X Y Z] [--hi X Y Z]
"""
import argparse
import math
import random
import sys


def block(rng, lo, hi, k):
    lines = []
    for _ in range(k):
        o = [lo[i] + (hi[i] - lo[i]) * rng.random() for i in range(3)]
        while True:
            d = [rng.gauss(0.0, 1.0) for _ in range(3)]
            n = math.sqrt(sum(x * x for x in d))
            if n > 1e-6:
                break
        lines.append(",".join("%.6g" % v for v in o + [x / n for x in d]) + ",0,inf\n")
    return "".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("n", type=int)
    ap.add_argument("out")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--lo", type=float, nargs=3, default=[-0.99, 0.01, -0.99])
    ap.add_argument("--hi", type=float, nargs=3, default=[0.99, 1.98, 0.98])
    a = ap.parse_args()
    rng = random.Random(a.seed)
    k = 4096
    text = block(rng, a.lo, a.hi, k)
    with open(a.out, "w") as f:
        f.write("ox,oy,oz,dx,dy,dz,tmin,tmax\n")
        for _ in range(a.n // k):
            f.write(text)
        rest = a.n % k
        if rest:
            f.write("".join(text.splitlines(True)[:rest]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
