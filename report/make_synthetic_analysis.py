#!/usr/bin/python3
"""Write a synthetic DIR/analysis/ (the files of docs/analysis-files.md) for developing and
testing the report.  The shapes are only plausible, not physics: this is test data.

    /usr/bin/python3 report/make_synthetic_analysis.py OUTDIR [--seed N]

writes OUTDIR/analysis/{summary.json, force_curves.csv, ...}.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

D = 0.02            # rod diameter, m
DG = 0.002          # grain diameter, m
RHO = 3000.0        # grain density, kg/m^3
MU = 0.3
G = 9.81
PHI0 = 0.61
ALPHA = 35.0
V_C = math.sqrt(2 * G * DG)
SPEEDS = [0.2, 0.5, 1.0, 1.6, 2.0]
MAX_DEPTH = 0.05    # rod travel, m
BED_DEPTH = 0.06
M_GRAIN = RHO * math.pi / 6 * DG ** 3
SQ = math.sqrt(G / D)
PEAK_C = 5.0        # peak force = PEAK_C * v0^2 (N, v0 in m/s)
FIELD_T = [0.7, 1.0, 1.3]


def f_z(depth):
    return ALPHA * MU * RHO * G * D ** 2 * np.clip(depth, 0, None)


def t_tilde(depth, v0):
    return depth / v0 * SQ


def force_model(depth, v0, rng):
    tt = t_tilde(np.clip(depth, 0, None), v0)
    fz = f_z(depth)
    # transient plateau ~ v0^2 that has gone by t~ = 1
    smooth = fz + 1.2 * v0 ** 2 * np.clip(1 - tt, 0, None) ** 1.5 * (1 - np.exp(-np.clip(depth, 0, None) / 0.001))
    peak = PEAK_C * v0 ** 2 * np.exp(-0.5 * ((depth - 0.002) / 0.0007) ** 2)
    raw = smooth + peak
    raw = np.where(depth <= 0, 0.0, raw)
    noise = rng.normal(0, 0.08 * (0.3 + fz), depth.size) * (depth > 0)
    return raw + noise


def moving_average(y, n):
    k = np.ones(n) / n
    ypad = np.pad(y, (n // 2, n - 1 - n // 2), mode="edge")
    return np.convolve(ypad, k, mode="valid")


def write_csv(path, header, rows):
    with open(path, "w") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join("nan" if (isinstance(x, float) and math.isnan(x)) else repr(float(x))
                             if not isinstance(x, str) else x for x in r) + "\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("outdir")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args(argv)
    rng = np.random.default_rng(a.seed)
    out = os.path.join(a.outdir, "analysis")
    os.makedirs(out, exist_ok=True)

    # ---------------------------------------------------------------- force curves
    step = 0.0002
    depth = np.arange(-0.002, MAX_DEPTH + 1e-12, step)
    n_avg = int(round(DG / step))
    fc_rows, pm_rows, speed_entries = [], [], []
    smoothed_by_v = {}
    for v0 in SPEEDS:
        raw = force_model(depth, v0, rng)
        sm = moving_average(raw, n_avg)
        smoothed_by_v[v0] = sm
        excl = (depth < 0.004).astype(int)
        fz = f_z(depth)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where((excl == 1) | (depth <= 0), np.nan, sm / fz)
        time = (depth - depth[0]) / v0
        tt = t_tilde(depth, v0)
        for i in range(depth.size):
            fc_rows.append((v0, depth[i], time[i], tt[i], raw[i], sm[i], raw[i] / v0 ** 2,
                            ratio[i], excl[i]))
        t_contact = -depth[0] / v0
        for i in np.nonzero((depth >= 0) & (depth <= D / 2))[0]:
            pm_rows.append((v0, time[i] - t_contact, depth[i], raw[i]))
        ipk = int(np.argmax(np.where(depth < 0.005, raw, -1)))
        crossover = 1.0 + rng.normal(0, 0.05)
        speed_entries.append({
            "v0_m_s": v0, "peak_force_N": float(raw[ipk]),
            "peak_force_uncertainty_N": float(0.05 * raw[ipk] + 0.1),
            "peak_depth_m": float(depth[ipk]),
            "realizations": 4, "peak_quasi_static_N": 0.05,
            "alpha_late": float(ALPHA + rng.normal(0, 2)), "alpha_late_uncertainty": 3.0,
            "max_t_tilde": float(t_tilde(MAX_DEPTH, v0)),
            "crossover_t_tilde": crossover if t_tilde(MAX_DEPTH, v0) > 1.1 else None,
            "crossover_t_tilde_uncertainty": 0.1 if t_tilde(MAX_DEPTH, v0) > 1.1 else None,
            "first_reach_t_tilde": crossover - 0.05 if t_tilde(MAX_DEPTH, v0) > 1.1 else None,
        })
    write_csv(os.path.join(out, "force_curves.csv"),
              "v0_m_s,depth_m,time_s,t_tilde,force_z_N,force_smoothed_N,force_over_v0sq_N_s2_m2,"
              "f_over_fz,peak_excluded".split(","), fc_rows)
    write_csv(os.path.join(out, "peak_morphology.csv"),
              "v0_m_s,time_after_contact_s,depth_m,force_z_N".split(","), pm_rows)

    # ---------------------------------------------------------------- statistics
    st_rows = []
    sd = np.arange(0.0005, MAX_DEPTH + 1e-12, 0.0005)
    for v0 in SPEEDS:
        tt = t_tilde(sd, v0)
        r = v0 / V_C
        phc = PHI0 + 0.03 * np.exp(-0.5 * ((sd - 0.002) / 0.001) ** 2) \
            - 0.04 * (1 - np.exp(-sd / 0.006)) + rng.normal(0, 0.004, sd.size)
        phe = PHI0 + 0.01 * np.exp(-0.5 * ((sd - 0.002) / 0.001) ** 2) \
            - 0.05 * (1 - np.exp(-sd / 0.004)) + rng.normal(0, 0.004, sd.size)
        vz = 0.08 * v0 * np.exp(-tt) * (1 - tt) + rng.normal(0, 0.002 * v0, sd.size)
        dphi = -0.004 * r * np.clip(1 - tt, 0, None) + rng.normal(0, 0.0015, sd.size)
        aphi = PHI0 + dphi
        fast_n = np.maximum(1, 400 * np.exp(-(tt / 0.9) ** 4) * (1 + 0.1 * rng.normal(size=sd.size)))
        slow_n = 30 + 600 * (1 - np.exp(-tt)) * (1 + 0.05 * rng.normal(size=sd.size))
        fast_p = fast_n * M_GRAIN * 0.2 * v0
        slow_p = slow_n * M_GRAIN * v0 / 150
        mean_p = M_GRAIN * 0.05 * math.sqrt(G * D) * np.where(tt > 1, 1 / tt, 1 / tt ** 0.4) \
            * (1 + 0.05 * rng.normal(size=sd.size))
        sm = np.interp(sd, depth, smoothed_by_v[v0])
        mass = sm / (MU * G) * (1 + 0.1 * rng.normal(size=sd.size))
        time = sd / v0
        for i in range(sd.size):
            st_rows.append((v0, time[i], sd[i], tt[i], phc[i], phe[i], vz[i], aphi[i], dphi[i],
                            dphi[i] / r, fast_p[i], round(fast_n[i]), slow_p[i], round(slow_n[i]),
                            mean_p[i], mass[i], MU * G * mass[i], sm[i]))
    write_csv(os.path.join(out, "statistics.csv"),
              ("v0_m_s,time_s,depth_m,t_tilde,phi_center,phi_edge,annulus_v_z_m_s,annulus_phi,"
               "annulus_dphi,annulus_dphi_over_v0_vc,fast_momentum_kg_m_s,fast_count,"
               "slow_momentum_kg_m_s,slow_count,mean_moving_momentum_kg_m_s,moving_mass_kg,"
               "mu_g_moving_mass_N,force_z_N").split(","), st_rows)

    # ---------------------------------------------------------------- fields and strips
    r_c = (np.arange(40) + 0.5) * 0.001               # 0 .. 4 cm
    z_c = -0.005 + (np.arange(60) + 0.5) * 0.001      # -0.5 .. 5.5 cm
    R, Z = np.meshgrid(r_c, z_c)                      # shape (n_depth, n_r)
    f_rows, s_rows = [], []
    for v0 in SPEEDS:
        for tf in FIELD_T:
            tip = tf * v0 / SQ
            if tip > MAX_DEPTH:
                continue
            # vortex centred beside the rod edge near the tip: stream function psi(r, depth)
            rc, zc, w = 0.7 * D, 0.6 * tip, 0.5 * tip + 0.004
            psi = -v0 * 0.3 * w * np.exp(-((R - rc) ** 2 + (Z - zc) ** 2) / (2 * w ** 2))
            # v_r = d psi / d depth, v_depth = -d psi / d r; v_z (up positive) = -v_depth
            v_r = -(Z - zc) / w ** 2 * psi
            v_depth = (R - rc) / w ** 2 * psi
            below = np.exp(-((R / (0.6 * D)) ** 2 + ((Z - tip) / 0.006) ** 2))
            v_depth += v0 * below * (Z > tip)
            v_z = -v_depth + rng.normal(0, 0.003 * v0, R.shape)
            phi = PHI0 + 0.01 * rng.normal(size=R.shape) - 0.03 * np.exp(-((R - rc) ** 2 + (Z - zc) ** 2) / (2 * w ** 2))
            empty = (Z < 0) | ((R < D / 2) & (Z < tip))
            phi = np.where(empty, 0.0, np.clip(phi, 0, 0.74))
            v_r = np.where(empty, 0.0, v_r)
            v_z = np.where(empty, 0.0, v_z)
            speed = np.hypot(v_r, v_z)
            name = "field_v%.3f_t%.2f.csv" % (v0, tf)
            write_csv(os.path.join(out, name), "r_m,depth_m,phi,v_r_m_s,v_z_m_s,speed_m_s".split(","),
                      zip(R.ravel(), Z.ravel(), phi.ravel(), v_r.ravel(), v_z.ravel(), speed.ravel()))
            f_rows.append((v0, tf, tip, name))
            strip = (r_c >= 0.75 * D) & (r_c <= 1.25 * D)
            vz_strip = v_z[:, strip].mean(axis=1)
            for j in np.nonzero(z_c >= 0)[0]:
                s_rows.append((v0, tf, z_c[j], vz_strip[j]))
    write_csv(os.path.join(out, "fields.csv"), "v0_m_s,t_tilde,tip_depth_m,file".split(","), f_rows)
    write_csv(os.path.join(out, "strips.csv"), "v0_m_s,t_tilde,depth_m,v_z_m_s".split(","), s_rows)

    # ---------------------------------------------------------------- slices
    sl_rows = []
    for v0, tf in [(1.0, 1.0), (0.5, 1.0)]:
        tip = tf * v0 / SQ
        n = 2000
        half_w = 0.05
        x = rng.uniform(-half_w, half_w, 4 * n)
        z = rng.uniform(-0.001, BED_DEPTH, 4 * n)
        keep = ~((np.abs(x) < D / 2 + DG / 4) & (z < tip))
        x, z = x[keep][:n], z[keep][:n]
        rad = DG / 2 * np.sqrt(rng.uniform(0.05, 1, x.size))
        dist = np.hypot(np.abs(x) - D / 4, z - tip)
        speed = v0 * np.exp(-dist / 0.006) * rng.uniform(0.5, 1.2, x.size)
        speed = np.maximum(speed, v0 / 2000)
        name = "slice_v%.3f_t%.2f.csv" % (v0, tf)
        write_csv(os.path.join(out, name), "x_m,depth_m,section_radius_m,speed_m_s".split(","),
                  zip(x, z, rad, speed))
        sl_rows.append((v0, tf, tip, name))
    write_csv(os.path.join(out, "slices.csv"), "v0_m_s,t_tilde,tip_depth_m,file".split(","), sl_rows)

    # ---------------------------------------------------------------- summary.json
    pk = np.array([s["peak_force_N"] for s in speed_entries])
    sp = np.array(SPEEDS)
    expo, logc = np.polyfit(np.log(sp), np.log(pk), 1)   # synthetic data: any fit is fine here
    alphas = [s["alpha_late"] for s in speed_entries]
    summary = {
        "inputs": {"diameter_m": D, "grain_diameter_m": DG, "grain_density_kg_m3": RHO,
                   "friction": MU, "gravity_m_s2": G, "phi0": PHI0, "phi0_uncertainty": 0.005,
                   "v_c_definition_m_s": V_C, "source": "simulation"},
        "speeds": speed_entries,
        "alpha": {"value": float(np.mean(alphas)), "uncertainty": 2.5, "n_speeds": len(alphas)},
        "peak_law": {"prefactor": float(math.exp(logc)), "exponent": float(expo),
                     "exponent_uncertainty": 0.08},
        "crossover_t_tilde": {"value": 1.02, "uncertainty": 0.07},
        "v_c_m_s": V_C,
        "moving_mass_slope": {"value": 0.97, "uncertainty": 0.05},
        "table": [
            {"quantity": "alpha", "label": "α in F_z = α μ ρ_g g D² z", "ours": float(np.mean(alphas)),
             "uncertainty": 2.5, "paper": 35, "paper_uncertainty": 5, "paper_text": "35 ± 5",
             "pass": True, "note": "mean over 4 speeds"},
            {"quantity": "peak_exponent", "label": "peak force exponent in F_peak ∝ v0^n",
             "ours": float(expo), "uncertainty": 0.08, "paper": 2, "paper_uncertainty": None,
             "paper_text": "2", "pass": bool(abs(expo - 2) < 0.16), "note": ""},
            {"quantity": "crossover_t_tilde", "label": "crossover t̃", "ours": 1.02,
             "uncertainty": 0.07, "paper": 1, "paper_uncertainty": None, "paper_text": "1",
             "pass": True, "note": ""},
            {"quantity": "phi0", "label": "φ0", "ours": PHI0, "uncertainty": 0.005,
             "paper": 0.61, "paper_uncertainty": None, "paper_text": "~0.61", "pass": True,
             "note": ""},
            {"quantity": "v_c", "label": "v_c (m/s)", "ours": None, "uncertainty": None,
             "paper": 0.2, "paper_uncertainty": None, "paper_text": "~20 cm/s", "pass": None,
             "note": "synthetic: not determined (tests the null path)"},
            {"quantity": "moving_mass_slope", "label": "slope of F vs μ g M_moving", "ours": 0.97,
             "uncertainty": 0.05, "paper": 1, "paper_uncertainty": None, "paper_text": "1",
             "pass": False, "note": "synthetic <fail> example & escaping test"},
        ],
    }
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2, ensure_ascii=False)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
