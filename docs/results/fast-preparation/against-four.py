#!/usr/bin/python3
"""The new bed's realizations against the four of the campaign's bed, bin by bin.

    docs/results/fast-preparation/against-four.py REFERENCE_STUDY TEST_STUDY

For each 1 mm depth bin of F_z (0-30 mm) and each field cell within 3 D of the axis: z =
(mean of TEST's runs - mean of REFERENCE's 4) / (s_ref sqrt(1/4 + 1/n_test)), s_ref the
reference's standard deviation over its 4 realizations. Under one distribution z is Student's
t with 3 degrees of freedom: mean |z| 1.10, 14 % beyond 2. Also the column's mean v_z per run.
"""
import csv
import glob
import os
import sys

import numpy as np

ref, test = sys.argv[1:3]
ref_runs = sorted(glob.glob(os.path.join(ref, "v0.200*")))
test_runs = sorted(glob.glob(os.path.join(test, "v0.200*")))


def bins(run):
    a = np.genfromtxt(os.path.join(run, "force.csv"), delimiter=",", names=True)
    e = np.arange(0.0, 0.0305, 0.001)
    return np.array([a["force_z_N"][(a["depth_m"] > e[k]) & (a["depth_m"] <= e[k + 1])].mean() for k in range(30)])


def zs(o, n):
    s = o.std(0, ddof=1)
    ok = s > 0
    return (n.mean(0)[ok] - o.mean(0)[ok]) / (s[ok] * np.sqrt(1 / len(o) + 1 / len(n)))


def show(name, z):
    print(f"{name}: mean |z| {np.abs(z).mean():.2f}, beyond 2: {(np.abs(z) > 2).mean():.3f}")


o, n = np.array([bins(r) for r in ref_runs]), np.array([bins(r) for r in test_runs])
show("F_z, 1 mm bins", zs(o, n))
print("mean F_z over 5-30 mm:", "reference", o[:, 5:].mean(1).round(3), "test", n[:, 5:].mean(1).round(3))


def field(run, frame):
    rows = list(csv.DictReader(open(os.path.join(run, f"field_{frame}.csv"))))
    keep = [float(r["r_m"]) < 0.06 and float(r["depth_m"]) > 0 for r in rows]
    return {q: np.array([float(r[q]) for r, k in zip(rows, keep) if k]) for q in ("phi", "v_z_m_s")}


for frame in ("t0.70", "t1.00", "t1.30"):
    O, N = [field(r, frame) for r in ref_runs], [field(r, frame) for r in test_runs]
    for q in ("phi", "v_z_m_s"):
        show(f"{frame} {q}", zs(np.array([f[q] for f in O]), np.array([f[q] for f in N])))
    print(f"{frame} column mean v_z (r < 3 D):", "reference", [round(f["v_z_m_s"].mean(), 5) for f in O],
          "test", [round(f["v_z_m_s"].mean(), 5) for f in N])
