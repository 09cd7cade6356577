#!/usr/bin/env python3
"""bench/liggghts/soilbin_blade_stats.py: blade draught and vertical force means over the steady
travel of cases/soilbin_blade.json (0.04-0.12 m of travel = t in [0.8, 2.4] s at 0.05 m/s), with
the standard error from 20 consecutive block means (as trackdem's summary.json: block_average.c,
Flyvbjerg & Petersen 1989: SE = sd(block means) / sqrt(20), the last n % 20 samples dropped).

    python3 soilbin_blade_stats.py liggghts blade_force.txt
    python3 soilbin_blade_stats.py trackdem OUT/series.csv
"""
import math
import sys

T0, T1, BLOCKS = 0.8, 2.4, 20


def block_mean(x, blocks=BLOCKS):
    per = len(x) // blocks
    m = [sum(x[b * per:(b + 1) * per]) / per for b in range(blocks)]
    mean = sum(m) / blocks
    var = sum((v - mean) ** 2 for v in m) / (blocks - 1)
    return mean, math.sqrt(var / blocks), len(x)


def read(kind, path):
    t, fx, fz = [], [], []
    with open(path) as f:
        if kind == "liggghts":
            for line in f:
                if line.startswith("#") or not line.strip():
                    continue
                a = line.split()
                t.append(float(a[0])), fx.append(float(a[1])), fz.append(float(a[2]))
        else:
            head = f.readline().strip().split(",")
            it = 0
            ix = next(i for i, h in enumerate(head) if h.startswith("blade_draught"))
            iz = next(i for i, h in enumerate(head) if h.startswith("blade_vertical"))
            for line in f:
                a = line.strip().split(",")
                if len(a) < len(head):
                    continue
                t.append(float(a[it])), fx.append(float(a[ix])), fz.append(float(a[iz]))
    eps = 1e-5
    keep = [i for i, ti in enumerate(t) if T0 - eps <= ti <= T1 + eps]
    return [fx[i] for i in keep], [fz[i] for i in keep]


def main():
    if len(sys.argv) != 3 or sys.argv[1] not in ("liggghts", "trackdem"):
        sys.exit(__doc__)
    fx, fz = read(sys.argv[1], sys.argv[2])
    if len(fx) < 2 * BLOCKS:
        sys.exit(f"{sys.argv[2]}: {len(fx)} samples in [{T0}, {T1}] s: too few (the run is not complete?)")
    for name, x in (("draught_x", fx), ("vertical_z", fz)):
        m, se, n = block_mean(x)
        print(f"{sys.argv[1]} {name}: mean {m:.4f} N, block SE {se:.4f} N ({n} samples, {BLOCKS} blocks)")


if __name__ == "__main__":
    main()
