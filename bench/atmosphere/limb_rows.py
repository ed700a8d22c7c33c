#!/usr/bin/env python3
"""The sky of the limb from just outside the atmosphere: lut against the exact reference.

Writes 120 rows per viewer altitude (100, 400, 1000 km above Earth's bottom radius): 40
tangent altitudes from 0.5 to 59 km (crowded low), each with the sun's cosine 0.7, 0.2 and
0.02 at the viewer and a random azimuth (seeded). Runs `orrery eval --params earth
--scattering single` with --method reference and --method lut (and lut of a second binary,
if given), and prints per altitude the median, 90th percentile and maximum of the worst
channel's relative error of the single-scattered radiance (rayleigh + mie).

From 100 and 400 km the lut method looks these rays up in the viewer's own sky-view table
(atmosphere::space_sky_view: the limb band wider than 1 degree); from 1000 km it marches
them. Benchmarks are not tests.

  bench/atmosphere/limb_rows.py build/apps/orrery/orrery [OLD_ORRERY]
"""
import csv
import math
import os
import random
import subprocess
import sys
import tempfile

BOTTOM_M, TOP_M = 6360e3, 6420e3  # the earth preset's radii (atmosphere/src/presets.cpp)


def rows():
    rng = random.Random(3)
    out = ["r_m,mu,mu_s,nu"]
    for alt in (100e3, 400e3, 1000e3):
        r = BOTTOM_M + alt
        for k in range(40):
            p = BOTTOM_M + 0.5e3 + (k / 39.0) ** 1.5 * 58.5e3  # the impact parameter
            mu = -math.sqrt(1.0 - (p / r) ** 2)
            for mu_s in (0.7, 0.2, 0.02):
                phi = rng.uniform(0.0, math.pi)
                nu = mu * mu_s + math.sqrt((1 - mu * mu) * (1 - mu_s * mu_s)) * math.cos(phi)
                out.append("%.3f,%.9f,%.6f,%.9f" % (r, mu, mu_s, nu))
    return "\n".join(out) + "\n"


def evaluate(binary, method, points):
    res = subprocess.run([binary, "eval", "--params", "earth", "--method", method, "--scattering", "single",
                          "--points", points], capture_output=True, text=True)
    if res.returncode != 0:
        sys.exit("limb_rows: %s eval --method %s failed (%d): %s" % (binary, method, res.returncode, res.stderr.strip()))
    return list(csv.DictReader(res.stdout.splitlines()))


def table(name, ref, got):
    by_alt = {}
    for a, b in zip(ref, got):
        alt = round((float(a["r_m"]) - BOTTOM_M) / 1e3)
        errs = []
        for c in "rgb":
            x = float(a["rayleigh_" + c]) + float(a["mie_" + c])
            y = float(b["rayleigh_" + c]) + float(b["mie_" + c])
            if x > 1e-9:
                errs.append(abs(y - x) / x)
        by_alt.setdefault(alt, []).append(max(errs) if errs else 0.0)
    for alt, e in sorted(by_alt.items()):
        e.sort()
        print("| %s | %d km | %d | %.3f %% | %.3f %% | %.3f %% |" %
              (name, alt, len(e), 100 * e[len(e) // 2], 100 * e[int(len(e) * 0.9)], 100 * e[-1]))


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__.strip().splitlines()[-1].strip())
    binaries = sys.argv[1:]
    for b in binaries:
        if not (os.path.isfile(b) and os.access(b, os.X_OK)):
            sys.exit("limb_rows: %s is not an executable orrery binary" % b)
    with tempfile.TemporaryDirectory() as tmp:
        points = os.path.join(tmp, "limb_rows.csv")
        with open(points, "w") as f:
            f.write(rows())
        ref = evaluate(binaries[0], "reference", points)
        print("| binary | viewer altitude | rows | median | p90 | max |")
        print("|---|---|---|---|---|---|")
        table("new", ref, evaluate(binaries[0], "lut", points))
        if len(binaries) == 2:
            table("old", ref, evaluate(binaries[1], "lut", points))


if __name__ == "__main__":
    main()
