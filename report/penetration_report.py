"""The report of a free-flight or constant-force study (docs/dynamic-intrusion.md).

Draws, from DIR/analysis/ and the runs' force.csv only (no physics here): every trajectory with
the Katsuragi & Durian law fitted to it; for free flight the final depth against H = drop height
+ depth on log axes with Uehara's slope 1/3; for constant force the final depth against the
quasi-static law's depth (F + m g) / (alpha mu rho_g g D^2). Writes DIR/report/index.html.
"""
import csv
import html
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

E = html.escape


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _num(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def _finish(fig, axes, outdir, name, xlabel, ylabel, title, legend=True):
    """Labels, saves NAME.png (150 dpi) and returns the HTML block that shows it."""
    axes.set_xlabel(xlabel)
    axes.set_ylabel(ylabel)
    if legend:
        axes.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, name + ".png"), dpi=150)
    plt.close(fig)
    return '<h3>%s</h3><img src="%s.png" alt="%s">' % (E(title), name, name)


def write(root, summary, outdir):
    adir = os.path.join(root, "analysis")
    table = _rows(os.path.join(adir, "penetration.csv"))
    fits = _rows(os.path.join(adir, "katsuragi_durian_fits.csv"))
    blocks = []

    fig, (ax_z, ax_v) = plt.subplots(1, 2, figsize=(9, 3.6))
    t_end, z_top = 0.0, 0.0
    for k, r in enumerate(table):
        run = json.load(open(os.path.join(root, r["dir"], "run.json")))
        t0 = run.get("start_time_s", 0.0)
        dem = _rows(os.path.join(root, r["dir"], "force.csv"))
        t = [1e3 * (float(x["time_s"]) - t0) for x in dem]
        t_end = max([t_end] + t)
        z_top = max([z_top] + [1e3 * float(x["depth_m"]) for x in dem])
        c = "C%d" % (k % 10)
        ax_z.plot(t, [1e3 * float(x["depth_m"]) for x in dem], color=c, lw=1, label=r["dir"])
        ax_v.plot(t, [float(x["speed_m_s"]) for x in dem], color=c, lw=1)
        mine = [x for x in fits if x["dir"] == r["dir"]]
        if mine:
            tf = [1e3 * float(x["time_s"]) for x in mine]
            ax_z.plot(tf, [1e3 * float(x["depth_m"]) for x in mine], color=c, ls="--", lw=1)
            ax_v.plot(tf, [float(x["speed_m_s"]) for x in mine], color=c, ls="--", lw=1)
    # The fitted law may run on far past the DEM's stop (or never stop): the DEM's span is shown.
    for ax in (ax_z, ax_v):
        ax.set_xlim(0, 1.5 * t_end)
    ax_z.set_ylim(top=1.3 * z_top if z_top > 0 else None)
    ax_z.set_xlabel("time since release (ms)")
    ax_z.set_ylabel("tip depth (mm)")
    ax_v.set_xlabel("time since release (ms)")
    ax_v.set_ylabel("downward speed (m/s)")
    ax_z.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "trajectories.png"), dpi=150)
    plt.close(fig)
    blocks.append('<h3>Trajectories</h3><img src="trajectories.png" alt="trajectories">'
                  "<p>Solid: DEM. Dashed: Katsuragi &amp; Durian's law with the k and d1 fitted to the run.</p>")

    if summary.get("mode") == "free-flight":
        pts = [(_num(r["total_drop_m"]), _num(r["final_depth_m"])) for r in table if r["stop_time_s"]]
        pts = [(h, d) for h, d in pts if h and d and h > 0 and d > 0]
        if pts:
            fig, ax = plt.subplots(figsize=(4.5, 3.6))
            ax.loglog([1e3 * h for h, _ in pts], [1e3 * d for _, d in pts], "o")
            u = summary.get("uehara_slope")
            h0, d0 = pts[0]
            hs = [min(h for h, _ in pts), max(h for h, _ in pts)]
            ax.loglog([1e3 * h for h in hs], [1e3 * d0 * (h / h0) ** (1.0 / 3.0) for h in hs], "k--", lw=1,
                      label="slope 1/3 (Uehara et al.)")
            if u and u.get("slope") is not None:
                ax.set_title("fitted slope %.2f \u00b1 %.2f" % (u["slope"], u["uncertainty"]), fontsize=9)
            blocks.append(_finish(fig, ax, outdir, "uehara", "H = drop height + depth (mm)", "final depth (mm)",
                                  "Depth against H"))
    else:
        pts = [(_num(r["quasistatic_depth_m"]), _num(r["final_depth_m"])) for r in table]
        pts = [(q, d) for q, d in pts if q is not None and d is not None]
        if pts:
            fig, ax = plt.subplots(figsize=(4.5, 3.6))
            ax.plot([1e3 * q for q, _ in pts], [1e3 * d for _, d in pts], "o")
            top = 1e3 * max(max(q for q, _ in pts), max(d for _, d in pts))
            ax.plot([0, top], [0, top], "k--", lw=1, label="final depth = (F + m g) / (\u03b1 \u03bc \u03c1 g D\u00b2)")
            blocks.append(_finish(fig, ax, outdir, "constant_force", "quasi-static depth (mm)", "final depth (mm)",
                                  "Final depth against the quasi-static law"))
        else:
            blocks.append("<p class=skip>Not drawn: no alpha (set analysis.alpha_from to a constant-speed study on the same bed).</p>")

    head = list(table[0].keys()) if table else []
    rows = "".join("<tr>%s</tr>" % "".join("<td>%s</td>" % E(r[h]) for h in head) for r in table)
    blocks.append("<h3>Runs</h3><table><tr>%s</tr>%s</table>" % ("".join("<th>%s</th>" % E(h) for h in head), rows))
    page = ("<!doctype html><html><head><meta charset=utf-8><title>intrude: %s study</title>"
            "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}img{max-width:100%%}"
            "table{border-collapse:collapse;font-size:11px}td,th{border:1px solid #ccc;padding:2px 4px}</style>"
            "</head><body><h1>%s study</h1>%s</body></html>") % (E(summary.get("mode", "")), E(summary.get("mode", "")), "".join(blocks))
    path = os.path.join(outdir, "index.html")
    with open(path, "w") as f:
        f.write(page)
    return path
