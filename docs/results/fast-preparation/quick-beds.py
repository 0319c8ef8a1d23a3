#!/usr/bin/python3
"""Each run's mean F_z over 5-30 mm and the column's mean v_z within 3 D of the axis at each
t~ frame, for every v0.200* run under the folders given (quick-bed beds compared).

    docs/results/fast-preparation/quick-beds.py runs/quickcheck/default_s1 runs/quickcheck/fast_s1 runs/quickcheck/default_s2
"""
import csv
import glob
import os
import sys

import numpy as np

print("bed, run, F_z 5-30 mm (N), v_z t0.70, v_z t1.00, v_z t1.30 (mm/s)")
for study in sys.argv[1:]:
    for run in sorted(glob.glob(os.path.join(study, "v0.200*"))):
        a = np.genfromtxt(os.path.join(run, "force.csv"), delimiter=",", names=True)
        m = (a["depth_m"] >= 0.005) & (a["depth_m"] <= 0.030)
        vz = []
        for frame in ("t0.70", "t1.00", "t1.30"):
            rows = list(csv.DictReader(open(os.path.join(run, f"field_{frame}.csv"))))
            v = [float(r["v_z_m_s"]) for r in rows if float(r["r_m"]) < 0.06 and float(r["depth_m"]) > 0]
            vz.append(1e3 * np.mean(v))
        print(f"{os.path.basename(study)}, {os.path.basename(run)}, {a['force_z_N'][m].mean():.4f}, " + ", ".join(f"{x:.3f}" for x in vz))
