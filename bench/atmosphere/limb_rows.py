#!/usr/bin/env python3
"""The sky of the limb from just outside the atmosphere: lut against the exact reference.

Writes 120 rows per viewer altitude (100, 400, 1000 km above Earth's bottom radius): 40
tangent altitudes from 0.5 to 59 km (crowded low), each with the sun's cosine 0.7, 0.2 and
0.02 at the viewer and a random azimuth (seeded). Runs `orrery eval --params earth
--scattering single` with --method reference and --method lut (and lut of a second binary,
if given), and prints per altitude the median, 90th percentile and maximum of the worst
channel's relative error of the single-scattered radiance (rayleigh + mie).

The lut method looks these rays up in the viewer's own sky-view table (atmosphere::
space_sky_view: the limb band wider than LutSpec::space_sky_view_band_deg, 0.1 degrees,
which holds for Earth out to about 29,000 km up). Benchmarks are not tests.

With --far the viewers are 6000 and 20,000 km up (South America's and earth_space's), and
each tangent altitude is taken at 24 azimuths from the sun's side round to the far side,
with the sun's cosine 0.77, 0.34, 0.02 and -0.2 at the viewer: the ring crosses the
planet's shadow somewhere in most of them. The last three columns keep the rows a picture
shows (radiance above a thousandth of the brightest row's at that altitude).

  bench/atmosphere/limb_rows.py [--far] build/apps/orrery/orrery [OLD_ORRERY]
"""
import csv
import math
import os
import random
import subprocess
import sys
import tempfile

BOTTOM_M, TOP_M = 6360e3, 6420e3  # the earth preset's radii (atmosphere/src/presets.cpp)


def rows(far):
    rng = random.Random(3)
    out = ["r_m,mu,mu_s,nu"]
    if not far:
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
    # --far: the ring of a far viewer (earth_space is 20,000 km up, South America 6000 km),
    # every azimuth in turn, so that the rows cross the planet's shadow wherever it cuts the
    # ring; the sun high, low, at the viewer's horizon and below it.
    for alt in (6000e3, 20000e3):
        r = BOTTOM_M + alt
        for k in range(40):
            p = BOTTOM_M + 0.5e3 + (k / 39.0) ** 1.5 * 58.5e3
            mu = -math.sqrt(1.0 - (p / r) ** 2)
            for mu_s in (0.77, 0.34, 0.02, -0.2):
                for i in range(24):
                    phi = math.pi * (i + 0.5) / 24.0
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
        lum = sum(float(a["rayleigh_" + c]) + float(a["mie_" + c]) for c in "rgb")
        by_alt.setdefault(alt, []).append((max(errs) if errs else 0.0, lum))
    for alt, rows_ in sorted(by_alt.items()):
        e = sorted(x for x, _ in rows_)
        # The rows a picture shows: radiance above a thousandth of the brightest row's.
        top = max(l for _, l in rows_)
        seen = sorted(x for x, l in rows_ if l > 1e-3 * top)
        print("| %s | %d km | %d | %.3f %% | %.3f %% | %.3f %% | %d | %.3f %% | %.3f %% |" %
              (name, alt, len(e), 100 * e[len(e) // 2], 100 * e[int(len(e) * 0.9)], 100 * e[-1], len(seen),
               100 * seen[int(len(seen) * 0.99)], 100 * seen[-1]))


def main():
    args = sys.argv[1:]
    far = "--far" in args
    binaries = [a for a in args if a != "--far"]
    if len(binaries) not in (1, 2):
        sys.exit(__doc__.strip().splitlines()[-1].strip())
    for b in binaries:
        if not (os.path.isfile(b) and os.access(b, os.X_OK)):
            sys.exit("limb_rows: %s is not an executable orrery binary" % b)
    with tempfile.TemporaryDirectory() as tmp:
        points = os.path.join(tmp, "limb_rows.csv")
        with open(points, "w") as f:
            f.write(rows(far))
        ref = evaluate(binaries[0], "reference", points)
        print("| binary | viewer altitude | rows | median | p90 | max | rows above 1e-3 of the brightest | their p99 | their max |")
        print("|---|---|---|---|---|---|---|---|---|")
        table("new", ref, evaluate(binaries[0], "lut", points))
        if len(binaries) == 2:
            table("old", ref, evaluate(binaries[1], "lut", points))


if __name__ == "__main__":
    main()
