"""The report's figures.  Each draws only columns of the analysis files (docs/analysis-files.md)
plus the arithmetic needed to draw them (unit changes, evaluating the given power law on a grid,
reference lines, reshaping a grid).  No fits, smoothing or statistics here.

Every figure function takes (analysis, style) and returns (fig, caption_html); it raises
report_data.Skip with a reason when its input is missing or empty.
"""
import html
import math

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import colors as mcolors  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from report_data import Skip, cluster, num, pick_targets, same  # noqa: E402

TT = r"$\tilde t$"
MM = 1e3      # m -> mm
CM = 1e2      # m -> cm

# Sign convention assumed for v_z: the lab z component, z pointing up (against gravity), so the
# rate of change of depth is -v_z.  Used only to draw streamlines in the (r, depth) plane.
VZ_UP_POSITIVE = True

plt.rcParams.update({
    "font.size": 9, "axes.labelsize": 9, "axes.titlesize": 9, "legend.fontsize": 7.5,
    "xtick.labelsize": 8, "ytick.labelsize": 8, "lines.linewidth": 1.1,
    "legend.frameon": False, "figure.dpi": 150, "savefig.dpi": 150,
    "axes.spines.top": True, "axes.spines.right": True, "pdf.fonttype": 42,
})


# ------------------------------------------------------------------ colours and labels

class Style:
    """One colour per speed, the same in every figure."""

    def __init__(self, speeds):
        self.speeds = sorted(set(float(v) for v in speeds if v and np.isfinite(v) and v > 0))
        self.cmap = plt.get_cmap("viridis")
        if len(self.speeds) >= 2:
            self.norm = mcolors.LogNorm(self.speeds[0], self.speeds[-1], clip=True)
        else:
            self.norm = None

    def color(self, v0):
        if self.norm is None or not (v0 > 0):
            return self.cmap(0.35)
        return self.cmap(0.88 * float(self.norm(v0)))


def vlabel(v0):
    """Speed label in cm/s, the paper's unit."""
    return r"$v_0$ = %s cm/s" % ("%.3g" % (v0 * CM))


def vtext(v0):
    return "%s cm/s" % ("%.3g" % (v0 * CM))


def tt_fmt(t):
    return "%.2f" % t


def _finite(*arrays):
    m = np.ones(len(arrays[0]), dtype=bool)
    for a in arrays:
        m &= np.isfinite(a)
    return m


def _positive(*arrays):
    m = _finite(*arrays)
    for a in arrays:
        m &= a > 0
    return m


def _speed_legend(ax, **kw):
    kw.setdefault("loc", "best")
    ax.legend(**kw)


def _plain_log_ticks(axis, lo, hi):
    """Ticks 1, 2, 5 x 10^k with plain labels on a log axis spanning less than ~3 decades."""
    if not (lo > 0 and hi > lo) or hi / lo > 2000:
        return
    k0, k1 = int(math.floor(math.log10(lo))), int(math.ceil(math.log10(hi)))
    ticks = [m * 10.0 ** k for k in range(k0, k1 + 1) for m in (1, 2, 5) if lo <= m * 10.0 ** k <= hi]
    if len(ticks) >= 2:
        axis.set_ticks(ticks)
        axis.set_ticklabels(["%g" % t for t in ticks])
        axis.set_minor_formatter(matplotlib.ticker.NullFormatter())


def _at_least_decades(lo, hi, decades):
    """Limits of a log axis widened about their geometric centre to span >= decades."""
    if not (lo > 0 and hi > 0):
        return lo, hi
    if math.log10(hi / lo) >= decades:
        return lo, hi
    c = math.sqrt(lo * hi)
    f = 10 ** (decades / 2)
    return c / f, c * f


# ------------------------------------------------------------------ 1. F(z)

def force_depth(an, st):
    fc = an.csv("force_curves.csv")
    fig, ax = plt.subplots(figsize=(5.2, 3.6), constrained_layout=True)
    for v0 in fc.speeds():
        t = fc.for_speed(v0)
        z, f = t.col("depth_m"), t.col("force_z_N")
        m = _finite(z, f)
        ax.plot(z[m] * MM, f[m], color=st.color(v0), lw=0.8, label=vlabel(v0))
    predicted = ""
    try:
        pr = an.csv("predictions.csv")
    except Skip:
        pr = None
    if pr is not None:
        for v0 in pr.speeds():
            t = pr.for_speed(v0)
            ax.plot(t.col("depth_m") * MM, t.col("force_z_N"), color=st.color(v0), lw=1.2, ls="--")
        predicted = (" Dashed: the model of <code>model.json</code> in the study folder "
                     "(<code>intrude fit</code>, <code>intrude predict</code>; "
                     "<code>analysis/predictions.csv</code>).")
    ax.axhline(0, color="0.6", lw=0.5)
    ax.set_xlabel(r"depth $z$ (mm)")
    ax.set_ylabel(r"force on the rod $F$ (N)")
    _speed_legend(ax, loc="upper left")
    cap = ("Drag force on the rod against the depth of its tip below the free surface, one line "
           "per intrusion speed $v_0$ (raw force rows, <code>force_curves.csv</code> "
           "<code>force_z_N</code>). Paper Fig. 1(e)." + predicted)
    return fig, cap


# ------------------------------------------------------------------ 2. peak vs v0

def peak_vs_speed(an, st):
    speeds = an.summary.get("speeds")
    if not isinstance(speeds, list) or not speeds:
        raise Skip("summary.json has no speeds[]")
    rows = []
    for s in speeds:
        if isinstance(s, dict) and s.get("peak_quasi_static_N_pending") is True:
            continue  # its quasi-static part waits for alpha's runs
        v, p, u = num(s, "v0_m_s"), num(s, "peak_force_N"), num(s, "peak_force_uncertainty_N")
        qs = num(s, "peak_quasi_static_N") or 0.0
        if v and p and v > 0 and p - qs > 0:
            rows.append((v, p - qs, u if u is not None else 0.0))
    if not rows:
        raise Skip("summary.json speeds[] has no peak_force_N above its quasi-static part")
    fig, ax = plt.subplots(figsize=(4.6, 3.6), constrained_layout=True)
    for v, p, u in rows:
        ax.errorbar([v], [p], yerr=[[min(u, 0.999 * p)], [u]], fmt="o", ms=5, color=st.color(v),
                    mec="k", mew=0.5, ecolor="k", elinewidth=0.8, capsize=2.5, zorder=3)
    law = an.block("peak_law")
    pre, ex, exu = num(law, "prefactor"), num(law, "exponent"), num(law, "exponent_uncertainty")
    vs = np.array([r[0] for r in rows])
    if pre is not None and ex is not None:
        grid = np.geomspace(vs.min() / 1.4, vs.max() * 1.4, 100)
        lab = r"fit $F_\mathrm{peak} - F_\mathrm{qs} = %.3g\,v_0^{\,n}$, $n = %.2f$" % (pre, ex)
        if exu is not None:
            lab += r" $\pm$ %.2f" % exu
        ax.plot(grid, pre * grid ** ex, "k-", lw=1, label=lab, zorder=2)
        ax.plot(grid, pre * grid ** 2, color="0.55", ls=":", lw=1,
                label=r"slope 2 (paper), same prefactor", zorder=1)
        ax.legend(loc="upper left")
    ax.set_xscale("log")
    ax.set_yscale("log")
    xlo, xhi = _at_least_decades(vs.min() / 1.4, vs.max() * 1.4, 1.0)
    ax.set_xlim(xlo, xhi)
    ps = np.array([r[1] for r in rows])
    ylo, yhi = _at_least_decades(min(ps.min(), ax.dataLim.y0) / 1.5, max(ps.max(), ax.dataLim.y1) * 1.5, 1.0)
    ax.set_ylim(ylo, yhi)
    _plain_log_ticks(ax.xaxis, xlo, xhi)
    _plain_log_ticks(ax.yaxis, ylo, yhi)
    ax.set_xlabel(r"intrusion speed $v_0$ (m/s)")
    ax.set_ylabel(r"peak force above quasi-static, $F_\mathrm{peak} - F_\mathrm{qs}$ (N)")
    ax.grid(True, which="both", lw=0.3, color="0.85")
    cap = ("Height of the initial force peak above its quasi-static part F<sub>qs</sub> = &alpha; &mu; "
           "&rho;<sub>g</sub> g D<sup>2</sup> z<sub>peak</sub>, against intrusion speed, log&ndash;log: "
           "the peak of each speed's mean curve over its realizations, with the realizations' scatter "
           "(<code>summary.json</code> <code>speeds[]</code>), and the power law fitted by the analysis "
           "(<code>peak_law</code>), F<sub>peak</sub> &minus; F<sub>qs</sub> = prefactor &times; "
           "v<sub>0</sub><sup>n</sup>. The dotted line has slope 2, the paper's v<sub>0</sub><sup>2</sup>, "
           "drawn with the fitted prefactor for comparison only. Paper Fig. 2(a).")
    if pre is None or ex is None:
        cap += " The power law was not determined (null in summary.json), so no line is drawn."
    return fig, cap


# ------------------------------------------------------------------ 3. peak morphology

def peak_morphology(an, st):
    pm = an.csv("peak_morphology.csv")
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(7.6, 3.3), constrained_layout=True)
    for v0 in pm.speeds():
        t = pm.for_speed(v0)
        ta, z, f = t.col("time_after_contact_s"), t.col("depth_m"), t.col("force_z_N")
        m = _finite(ta, f) & (ta > 0)
        a1.plot(ta[m] * 1e3, f[m], color=st.color(v0), lw=0.9, label=vlabel(v0))
        m = _finite(z, f)
        a2.plot(z[m] * MM, f[m], color=st.color(v0), lw=0.9, label=vlabel(v0))
    a1.set_xscale("log")
    tmax = a1.dataLim.x1
    if np.isfinite(tmax) and tmax > 0:
        a1.set_xlim(max(a1.dataLim.x0, 1e-3 * tmax), 1.3 * tmax)   # rows at ~0 would squash the axis
    a1.set_xlabel("time after first contact (ms)")
    a1.set_ylabel(r"force $F$ (N)")
    a2.set_xlabel(r"depth $z$ (mm)")
    a2.set_ylabel(r"force $F$ (N)")
    a1.set_title("(a) against time after contact")
    a2.set_title("(b) against depth")
    _speed_legend(a1, loc="upper left")
    cap = ("Shape of the initial force peak: raw force from first contact to a depth of D/2 "
           "(<code>peak_morphology.csv</code>), (a) against time after first contact on a "
           "logarithmic axis so that every speed's peak is visible, (b) against depth. "
           "Paper Fig. 2(b) and the inset of Fig. 2(c).")
    return fig, cap


# ------------------------------------------------------------------ 4. F / v0^2

def force_over_v0sq(an, st):
    fc = an.csv("force_curves.csv")
    zmax_mm = 20.0
    fig, ax = plt.subplots(figsize=(6.0, 3.6), constrained_layout=True)
    top, bottom = 0.0, 0.0
    spd = fc.speeds()
    for v0 in spd:
        t = fc.for_speed(v0)
        z, y = t.col("depth_m"), t.col("force_over_v0sq_N_s2_m2")
        m = _finite(z, y) & (z * MM <= zmax_mm)
        ax.plot(z[m] * MM, y[m], color=st.color(v0), lw=0.9, label=vlabel(v0))
        if v0 == spd[-1] and np.any(m):
            top, bottom = float(np.max(y[m])), float(np.min(y[m]))
    if top > 0:
        # the slow speeds' quasi-static force dominates F/v0^2 at depth: scale to the fastest
        ax.set_ylim(min(0.0, bottom) - 0.05 * top, 1.5 * top)
    ax.set_xlim(right=zmax_mm)
    ax.axhline(0, color="0.6", lw=0.5)
    ax.set_xlabel(r"depth $z$ (mm)")
    ax.set_ylabel(r"$F / v_0^2$ (N s$^2$ m$^{-2}$)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    cap = ("Force divided by v<sub>0</sub><sup>2</sup> over the first %g mm of travel "
           "(<code>force_curves.csv</code> <code>force_over_v0sq_N_s2_m2</code>); the peaks and the "
           "region just after them collapse if the peak scales as v<sub>0</sub><sup>2</sup>. The "
           "vertical range is set by the fastest speed; slow speeds' quasi-static force leaves "
           "the frame at depth. Paper Fig. 2(c)." % zmax_mm)
    return fig, cap


# ------------------------------------------------------------------ 5. phi centre / edge

def phi_center_edge(an, st):
    s = an.csv("statistics.csv")
    fig, ax = plt.subplots(figsize=(5.2, 3.6), constrained_layout=True)
    anyrow = False
    for v0 in s.speeds():
        t = s.for_speed(v0)
        z, pc, pe = t.col("depth_m"), t.col("phi_center"), t.col("phi_edge")
        m = _finite(z, pc)
        ax.plot(z[m] * MM, pc[m], color=st.color(v0), lw=1.0, ls="-")
        m2 = _finite(z, pe)
        ax.plot(z[m2] * MM, pe[m2], color=st.color(v0), lw=1.0, ls="--")
        anyrow |= bool(np.any(m) or np.any(m2))
    if not anyrow:
        raise Skip("statistics.csv has no finite phi_center / phi_edge")
    phi0 = an.inp("phi0")
    handles = [Line2D([], [], color=st.color(v), lw=1.5, label=vlabel(v)) for v in s.speeds()]
    handles += [Line2D([], [], color="k", ls="-", label=r"$\phi_\mathrm{center}$ ($r < D/4$)"),
                Line2D([], [], color="k", ls="--", label=r"$\phi_\mathrm{edge}$ ($|r - D/2| < d/2$)")]
    if phi0 is not None:
        ax.axhline(phi0, color="0.4", ls=":", lw=1)
        handles.append(Line2D([], [], color="0.4", ls=":", label=r"$\phi_0$ = %.3f" % phi0))
    ax.legend(handles=handles, loc="best", ncol=2)
    ax.set_xlabel(r"depth $z$ (mm)")
    ax.set_ylabel(r"packing fraction $\phi$ below the rod")
    cap = ("Packing fraction in a layer one grain diameter thick centred one diameter below the rod bottom, below "
           "its centre (r &lt; D/4, solid) and below its edge (|r &minus; D/2| &lt; d/2, dashed), "
           "against depth (<code>statistics.csv</code>); dotted: the bed's initial packing "
           "fraction &phi;<sub>0</sub>. Paper Fig. 2(d).")
    return fig, cap


# ------------------------------------------------------------------ 6. F / F_z vs t~

def f_over_fz(an, st):
    fc = an.csv("force_curves.csv")
    fig, ax = plt.subplots(figsize=(6.6, 4.0), constrained_layout=True)
    top = 0.0
    drawn = False
    for v0 in fc.speeds():
        t = fc.for_speed(v0)
        tt, r = t.col("t_tilde"), t.col("f_over_fz")
        m = _finite(tt, r)
        if not np.any(m):
            continue
        drawn = True
        ax.plot(tt[m], r[m], color=st.color(v0), lw=1.0, label=vlabel(v0))
        late = m & (tt >= 0.25)
        if np.any(late):
            top = max(top, float(np.max(r[late])))
    if not drawn:
        raise Skip("force_curves.csv has no finite f_over_fz")
    ax.axhline(1, color="k", lw=0.8, ls="--")
    ax.axvline(1, color="k", lw=0.8, ls=":")
    ax.set_xlim(left=0)
    if top > 0:
        ax.set_ylim(0, max(2.0, 1.1 * top))
    ax.set_xlabel(r"rescaled time %s = $(z/v_0)\sqrt{g/D}$" % TT)
    ax.set_ylabel(r"$F / F_z$")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ins = ax.inset_axes([0.42, 0.6, 0.55, 0.37])
    for v0 in fc.speeds():
        t = fc.for_speed(v0)
        z, fs = t.col("depth_m"), t.col("force_smoothed_N")
        m = _finite(z, fs)
        if t.has("peak_excluded"):
            m &= ~(t.col("peak_excluded") == 1)
        ins.plot(z[m] * MM, fs[m], color=st.color(v0), lw=0.9)
    ins.set_xlabel(r"$z$ (mm)", fontsize=7, labelpad=1)
    ins.set_ylabel(r"$F$ smoothed (N)", fontsize=7, labelpad=1)
    ins.tick_params(labelsize=6.5)
    cap = ("Main panel: the smoothed drag force divided by the fitted quasi-static law "
           "F<sub>z</sub> = &alpha; &mu; &rho;<sub>g</sub> g D<sup>2</sup> z, against rescaled time "
           "t&#771; = (z/v<sub>0</sub>)&radic;(g/D), with the initial peak excluded (rows where "
           "<code>f_over_fz</code> is nan are not drawn); dashed: F/F<sub>z</sub> = 1, dotted: "
           "t&#771; = 1. The vertical range is set by the curves at t&#771; &ge; 0.25 (F/F<sub>z</sub> "
           "diverges as z &rarr; 0). Inset: smoothed force (<code>force_smoothed_N</code>) against "
           "depth, peak rows excluded. Paper Fig. 3(a).")
    return fig, cap


# ------------------------------------------------------------------ 7. annulus

def annulus(an, st):
    s = an.csv("statistics.csv")
    cols = [("annulus_v_z_m_s", r"annulus mean $v_z$ (cm/s)", CM, "(a)", "vertical velocity"),
            ("annulus_dphi", r"$\phi - \phi_0$", 1.0, "(b)", "packing fraction change"),
            ("annulus_dphi_over_v0_vc", r"$(\phi - \phi_0)\,/\,(v_0/v_c)$", 1.0, "(c)",
             r"scaled by $v_0/v_c$")]
    fig, axs = plt.subplots(1, 3, figsize=(10.0, 3.3), constrained_layout=True)
    drawn = False
    for ax, (c, lab, k, tag, title) in zip(axs, cols):
        for v0 in s.speeds():
            t = s.for_speed(v0)
            tt, y = t.col("t_tilde"), t.col(c)
            m = _finite(tt, y)
            drawn |= bool(np.any(m))
            ax.plot(tt[m], y[m] * k, color=st.color(v0), lw=1.0, label=vlabel(v0))
        ax.axhline(0, color="0.5", lw=0.6)
        ax.axvline(1, color="k", lw=0.8, ls=":")
        ax.set_xlabel(TT)
        ax.set_ylabel(lab)
        ax.set_title(tag, loc="left")
        ax.set_title(title, loc="right", fontsize=8)
        ax.set_xlim(left=0)
    if not drawn:
        raise Skip("statistics.csv has no finite annulus values")
    axs[0].legend(loc="best")
    vcd = an.inp("v_c_definition_m_s")
    cap = ("Averages over the annulus D &le; r &le; 3D/2 from 5 mm below the surface down to the rod "
           "tip, against t&#771; (<code>statistics.csv</code>): (a) mean vertical grain velocity "
           "<code>annulus_v_z_m_s</code>; (b) change of packing fraction &phi; &minus; &phi;<sub>0</sub>; "
           "(c) the same divided by v<sub>0</sub>/v<sub>c</sub>, which collapses the curves for "
           "t&#771; &lt; 1 in the paper. Dotted: t&#771; = 1. Paper Fig. 3(c&ndash;e).")
    if vcd is not None:
        cap += " In (c) v<sub>c</sub> = &radic;(2 g d) = %.3g m/s, the paper's definition." % vcd
    return fig, cap


# ------------------------------------------------------------------ 8. flow fields

def _read_field(an, listed):
    from report_data import read_csv
    f = read_csv(an.path_of(listed))
    r, z = f.col("r_m"), f.col("depth_m")
    n = len(f)
    nr = int(np.argmax(~same(z, z[0]))) if np.any(~same(z, z[0])) else n
    if nr <= 1 or n % nr:
        raise Skip("%s is not a regular grid (r fastest)" % f.name)
    nd = n // nr
    grid = {k: f.col(k).reshape(nd, nr) for k in ("phi", "v_r_m_s", "v_z_m_s")}
    r, z = r[:nr], z[::nr]
    if nd < 2:
        raise Skip("%s has a single row of depth" % f.name)
    if r[-1] < r[0]:            # streamplot needs increasing coordinates
        r = r[::-1]
        grid = {k: v[:, ::-1] for k, v in grid.items()}
    if z[-1] < z[0]:
        z = z[::-1]
        grid = {k: v[::-1, :] for k, v in grid.items()}
    return r, z, grid, f.name


def _field_choices(fields):
    """Per t~ group: (t~ group, row index of the fastest speed that has a field there)."""
    tt, v = fields.col("t_tilde"), fields.col("v0_m_s")
    out = []
    for rep, members in pick_targets(cluster(tt)):
        idx = [i for i in range(len(fields)) if np.isfinite(tt[i]) and
               any(same(tt[i], m) for m in members) and np.isfinite(v[i])]
        if idx:
            out.append(((rep, members), max(idx, key=lambda i: v[i])))
    return out


def flow_fields(an, st):
    fields = an.csv("fields.csv")
    fields.col("file")
    D = an.inp("diameter_m")
    choices = _field_choices(fields)
    if not choices:
        raise Skip("fields.csv lists no field with finite v0 and t~")
    n = len(choices)
    fig, axs = plt.subplots(1, n, figsize=(2.9 * n + 0.4, 4.6), constrained_layout=True,
                            squeeze=False)
    axs = axs[0]
    notes = []
    used = []
    for ax, ((rep, _), i) in zip(axs, choices):
        v0, tt, tip = fields.col("v0_m_s")[i], fields.col("t_tilde")[i], fields.col("tip_depth_m")[i]
        try:
            r, z, g, fname = _read_field(an, fields.col("file")[i])
        except Skip as e:
            ax.set_axis_off()
            ax.set_title("%s = %s: %s" % (TT, tt_fmt(tt), e), fontsize=7)
            notes.append(html.escape(str(e)))
            continue
        empty = ~(g["phi"] >= 0.05)
        vz = np.ma.masked_where(empty | ~np.isfinite(g["v_z_m_s"]), g["v_z_m_s"])
        vmax = float(np.ma.max(np.abs(vz))) if vz.count() else 1.0
        vmax = vmax if vmax > 0 else 1.0
        pc = ax.pcolormesh(r * MM, z * MM, vz * CM, cmap="RdBu_r", vmin=-vmax * CM, vmax=vmax * CM,
                           shading="nearest", rasterized=True)
        ax.set_facecolor("0.92")
        vr = np.where(empty, np.nan, g["v_r_m_s"])
        vd = np.where(empty, np.nan, -g["v_z_m_s"] if VZ_UP_POSITIVE else g["v_z_m_s"])
        try:
            ax.streamplot(r * MM, z * MM, np.ma.masked_invalid(vr), np.ma.masked_invalid(vd),
                          color="k", linewidth=0.6, density=1.1, arrowsize=0.7)
        except ValueError as e:   # e.g. a grid that is not evenly spaced
            notes.append("no streamlines for %s (%s)" % (html.escape(fname), html.escape(str(e))))
        top = min(0.0, float(np.min(z))) * MM - 1.0
        if D is not None and np.isfinite(tip):
            ax.add_patch(Rectangle((0, top), D / 2 * MM, tip * MM - top, facecolor="white",
                                   edgecolor="k", lw=0.6, zorder=4))
        ax.set_xlim(r[0] * MM - 0.5 * (r[1] - r[0]) * MM, r[-1] * MM + 0.5 * (r[1] - r[0]) * MM)
        dz = (z[1] - z[0]) * MM if len(z) > 1 else 1.0
        ax.set_ylim(z[-1] * MM + 0.5 * dz, z[0] * MM - 0.5 * dz)   # depth increases downward
        ax.set_aspect("equal")
        ax.set_xlabel(r"$r$ (mm)")
        ax.set_ylabel(r"depth $z$ (mm)")
        ax.set_title("%s = %s, %s" % (TT, tt_fmt(tt), vlabel(v0)))
        cb = fig.colorbar(pc, ax=ax, shrink=0.75, pad=0.02, location="bottom")
        cb.set_label(r"$v_z$ (cm/s, up $>$ 0)" if VZ_UP_POSITIVE else r"$v_z$ (cm/s)")
        used.append("t&#771; = %s: v<sub>0</sub> = %s" % (tt_fmt(tt), vtext(v0)))
    cap = ("Coarse-grained flow in the z&ndash;r plane (axisymmetric about the rod axis, "
           "<code>fields.csv</code> and its field files): colour is the vertical velocity "
           "v<sub>z</sub> (symmetric colour range per panel, red upward), black lines are "
           "streamlines of (v<sub>r</sub>, v<sub>z</sub>); the white rectangle is the rod, grey cells "
           "are empty (&phi; &lt; 0.05). Each panel shows the fastest speed that has a field at that "
           "t&#771; (%s). Paper Fig. 4(a, c, e), there at 160 cm/s." % "; ".join(used))
    if notes:
        cap += " Note: " + "; ".join(notes) + "."
    return fig, cap


# ------------------------------------------------------------------ 9. strip profiles

def strip_profiles(an, st):
    s = an.csv("strips.csv")
    try:
        fields = an.csv("fields.csv")
    except Skip:
        fields = None
    groups = pick_targets(cluster(s.col("t_tilde")))
    if not groups:
        raise Skip("strips.csv has no finite t_tilde")
    n = len(groups)
    fig, axs = plt.subplots(1, n, figsize=(3.1 * n + 1.4, 3.4), constrained_layout=True,
                            squeeze=False)
    axs = axs[0]
    for ax, (rep, members) in zip(axs, groups):
        inset = np.zeros(len(s), dtype=bool)
        for m in members:
            inset |= same(s.col("t_tilde"), m)
        t = s.subset(inset)
        for v0 in t.speeds():
            u = t.for_speed(v0)
            z, vz = u.col("depth_m"), u.col("v_z_m_s")
            m = _finite(z, vz)
            ax.plot(z[m] * MM, vz[m] * CM, color=st.color(v0), lw=1.0, label=vlabel(v0))
            if fields is not None:
                fm = same(fields.col("v0_m_s"), v0)
                fm &= np.array([any(same(x, mm) for mm in members) for x in fields.col("t_tilde")])
                for tip in fields.col("tip_depth_m")[fm][:1]:
                    if np.isfinite(tip):
                        ax.axvline(tip * MM, color=st.color(v0), ls="--", lw=0.8)
        ax.axhline(0, color="0.5", lw=0.6)
        ax.set_xlabel(r"depth $z$ (mm)")
        ax.set_ylabel(r"strip mean $v_z$ (cm/s)")
        ax.set_title("%s = %s" % (TT, tt_fmt(rep)))
    handles = [Line2D([], [], color=st.color(v), lw=1.2, label=vlabel(v)) for v in s.speeds()]
    handles.append(Line2D([], [], color="0.3", ls="--", lw=0.8, label="rod tip"))
    axs[-1].legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    cap = ("Vertical velocity against depth averaged over the strip 0.75 &le; r/D &le; 1.25 "
           "(<code>strips.csv</code>), one panel per field time t&#771;, one line per speed; dashed "
           "vertical lines mark the rod tip depth of the same colour's speed (from "
           "<code>fields.csv</code>). Positive v<sub>z</sub> is the column's sign as written by the "
           "analysis. Paper Fig. 4(b, d, f).")
    if fields is None:
        cap += " fields.csv is missing, so the tip depths are not drawn."
    return fig, cap


# ------------------------------------------------------------------ 10. momentum

def momentum(an, st):
    s = an.csv("statistics.csv")
    fig, axs = plt.subplots(2, 2, figsize=(8.0, 6.4), constrained_layout=True)
    (a, b), (c, d) = axs
    ref = None
    for v0 in s.speeds():
        t = s.for_speed(v0)
        tt = t.col("t_tilde")
        col = st.color(v0)
        for name, ls, ax in (("fast_momentum_kg_m_s", "--", a), ("slow_momentum_kg_m_s", "-", a),
                             ("fast_count", "--", b), ("slow_count", "-", b)):
            y = t.col(name)
            m = _positive(tt, y)
            ax.plot(tt[m], y[m], color=col, ls=ls, lw=1.0)
        y = t.col("mean_moving_momentum_kg_m_s")
        m = _positive(tt, y)
        c.plot(tt[m], y[m], color=col, lw=1.0, label=vlabel(v0))
        if ref is None and np.any(m) and tt[m].min() <= 1.0 <= tt[m].max():
            o = np.argsort(tt[m])
            ref = (v0, float(np.interp(1.0, tt[m][o], y[m][o])))
        x, f = t.col("mu_g_moving_mass_N"), t.col("force_z_N")
        m = _positive(x, f)
        d.plot(x[m], f[m], "o", ms=2.2, color=col, mew=0, alpha=0.8, label=vlabel(v0))
    for ax in (a, b):
        ax.set_yscale("log")
        ax.axvline(1, color="k", ls=":", lw=0.8)
        ax.set_xlabel(TT)
        ax.set_xlim(left=0)
    a.set_ylabel(r"summed momentum $\Sigma m|v|$ (kg m/s)")
    b.set_ylabel("number of grains")
    ls_handles = [Line2D([], [], color="k", ls="--", label=r"fast, $v > v_0/10$"),
                  Line2D([], [], color="k", ls="-", label=r"slow, $v_0/320 < v \leq v_0/80$")]
    a.legend(handles=ls_handles, loc="best")
    b.legend(handles=ls_handles, loc="best")
    a.set_title("(a) momentum of grains at $r > D/2$", loc="left")
    b.set_title("(b) grain counts", loc="left")
    c.set_xscale("log")
    c.set_yscale("log")
    c.axvline(1, color="k", ls=":", lw=0.8)
    if ref is not None:
        lo, hi = c.get_xlim()
        g = np.geomspace(max(lo, 0.3), hi, 50)   # the paper's line is about t~ > 1
        c.plot(g, ref[1] / g, "k-", lw=1.2, label=r"$\propto 1/\tilde t$")
        c.set_xlim(lo, hi)
    c.set_xlabel(TT)
    c.set_ylabel(r"mean momentum per moving grain (kg m/s)")
    c.set_title(r"(c) grains with $v > v_0/320$", loc="left")
    c.legend(loc="lower left", ncol=1)
    d.set_xscale("log")
    d.set_yscale("log")
    _one_to_one(d)
    d.set_xlabel(r"$\mu\, g\, M_\mathrm{moving}$ (N)")
    d.set_ylabel(r"force on the rod $F$ (N)")
    d.set_title(r"(d) $F$ against $\mu g M_\mathrm{moving}$", loc="left")
    d.legend(loc="upper left")
    cap = ("Grains by speed (<code>statistics.csv</code>). (a) Summed momentum &Sigma;m|v| of grains "
           "at r &gt; D/2, fast grains (v &gt; v<sub>0</sub>/10, dashed) and slow grains "
           "(v<sub>0</sub>/320 &lt; v &le; v<sub>0</sub>/80, solid), against t&#771;; (b) their "
           "numbers; (c) mean momentum per grain with v &gt; v<sub>0</sub>/320, log&ndash;log, with a "
           "1/t&#771; line")
    if ref is not None:
        cap += (" drawn through the %s curve at t&#771; = 1 (linear interpolation between its "
                "samples, for drawing only)" % vtext(ref[0]))
    cap += ("; (d) smoothed rod force against &mu; g &times; the mass of all grains moving faster "
            "than v<sub>0</sub>/320, with the 1:1 line. Dotted: t&#771; = 1. Paper Fig. 5.")
    return fig, cap


def _one_to_one(ax, **kw):
    lo = min(ax.get_xlim()[0], ax.get_ylim()[0])
    hi = max(ax.get_xlim()[1], ax.get_ylim()[1])
    ax.plot([lo, hi], [lo, hi], "k-", lw=1.0, label="1:1", zorder=1, **kw)
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    return lo, hi


# ------------------------------------------------------------------ 11. F vs mu g M

def force_vs_moving_mass(an, st):
    s = an.csv("statistics.csv")
    fig, ax = plt.subplots(figsize=(5.4, 5.0), constrained_layout=True)
    drawn = False
    for v0 in s.speeds():
        t = s.for_speed(v0)
        x, f = t.col("mu_g_moving_mass_N"), t.col("force_z_N")
        m = _positive(x, f)
        drawn |= bool(np.any(m))
        ax.plot(x[m], f[m], "o", ms=3, color=st.color(v0), mew=0, alpha=0.8, label=vlabel(v0))
    if not drawn:
        raise Skip("statistics.csv has no positive force_z_N / mu_g_moving_mass_N pairs")
    ax.set_xscale("log")
    ax.set_yscale("log")
    lo, hi = _one_to_one(ax)
    sl = an.block("moving_mass_slope")
    sv, su = num(sl, "value"), num(sl, "uncertainty")
    if sv is not None and sv > 0:
        lab = r"fitted slope %.3f" % sv + (r" $\pm$ %.3f" % su if su is not None else "")
        ax.plot([lo, hi], [sv * lo, sv * hi], color="C3", ls="--", lw=1.0,
                label=lab + r" ($F = s\,\mu g M$)")
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$\mu\, g\, M_\mathrm{moving}$ (N)   [$M$: grains with $v > v_0/320$]")
    ax.set_ylabel(r"force on the rod $F$ (N)")
    ax.grid(True, which="major", lw=0.3, color="0.85")
    ax.legend(loc="upper left")
    cap = ("Smoothed rod force against &mu; g &times; the mass of all grains moving faster than "
           "v<sub>0</sub>/320 (<code>statistics.csv</code>), one colour per speed, log&ndash;log, with "
           "the 1:1 line (black) of the paper")
    if sv is not None:
        cap += (" and, dashed, the slope fitted by the analysis (<code>summary.json</code> "
                "<code>moving_mass_slope</code>), drawn as F = s &mu; g M through the origin")
    cap += ". Paper Fig. 5(d)."
    return fig, cap


# ------------------------------------------------------------------ 12. slice

def bed_slice(an, st):
    sl = an.csv("slices.csv")
    v, tt, files = sl.col("v0_m_s"), sl.col("t_tilde"), sl.col("file")
    ok = [i for i in range(len(sl)) if np.isfinite(v[i]) and v[i] > 0]
    if not ok:
        raise Skip("slices.csv lists no slice with a finite v0")
    i = min(ok, key=lambda i: (abs(math.log(v[i] / 1.0)),
                               abs(tt[i] - 1.0) if np.isfinite(tt[i]) else 1e9))
    from report_data import read_csv
    g = read_csv(an.path_of(files[i]))
    x, z, rad, sp = (g.col(k) for k in ("x_m", "depth_m", "section_radius_m", "speed_m_s"))
    m = _finite(x, z, rad) & (rad > 0)
    if not np.any(m):
        raise Skip("%s has no grain with a finite position and radius" % g.name)
    v0 = v[i]
    tip = sl.col("tip_depth_m")[i]
    vmin, vmax = v0 / 320.0, v0
    spc = np.clip(np.where(np.isfinite(sp[m]), sp[m], vmin), vmin, vmax)
    xs, zs, rs = x[m] * MM, z[m] * MM, rad[m] * MM
    ratio = ((xs + rs).max() - (xs - rs).min() + 2) / max(1e-9, (zs + rs).max() - min(0, (zs - rs).min()) + 4)
    h = 4.4
    w = float(np.clip(0.8 * h * ratio + 1.5, 4.5, 10.0))
    fig, ax = plt.subplots(figsize=(w, h), constrained_layout=True)
    coll = EllipseCollection(2 * rs, 2 * rs, np.zeros_like(rs), units="xy",
                             offsets=np.column_stack([xs, zs]), offset_transform=ax.transData,
                             cmap="inferno", norm=mcolors.LogNorm(vmin, vmax), linewidths=0)
    coll.set_array(spc)
    ax.add_collection(coll)
    pad = 1.0
    top = min(0.0, float((zs - rs).min())) - 2.0
    D = an.inp("diameter_m")
    if D is not None and np.isfinite(tip):
        ax.add_patch(Rectangle((-D / 2 * MM, top - 10), D * MM, tip * MM - top + 10,
                               facecolor="0.6", edgecolor="0.3", lw=0.6, zorder=3))
    ax.set_xlim((xs - rs).min() - pad, (xs + rs).max() + pad)
    ax.set_ylim((zs + rs).max() + pad, top)      # depth increases downward
    ax.set_aspect("equal")
    ax.set_facecolor("white")
    ax.set_xlabel(r"$x$ along the slice plane (mm)")
    ax.set_ylabel(r"depth $z$ (mm)")
    ax.set_title(r"slice through the rod axis, %s, %s = %s" % (vlabel(v0), TT, tt_fmt(tt[i])))
    cb = fig.colorbar(coll, ax=ax, shrink=0.9, pad=0.02, extend="both", aspect=25)
    cb.set_label(r"grain speed $|v|$ (m/s)")
    cap = ("Grains cut by the vertical plane through the rod axis (<code>%s</code>), drawn as their "
           "circles of section in that plane, coloured by speed on a logarithmic scale from "
           "v<sub>0</sub>/320 (and slower) to v<sub>0</sub> (and faster); grey: the rod. The slice "
           "is the one at the speed closest to 1 m/s and t&#771; closest to 1 (%s, t&#771; = %s). "
           "Paper Fig. 1(b)." % (html.escape(files[i]), vtext(v0), tt_fmt(tt[i])))
    return fig, cap


# ------------------------------------------------------------------ the list

FIGURES = [
    ("force_depth", "Force against depth", force_depth),
    ("peak_vs_speed", "Peak force against speed", peak_vs_speed),
    ("peak_morphology", "Peak morphology", peak_morphology),
    ("force_over_v0sq", "Force scaled by v0²", force_over_v0sq),
    ("phi_center_edge", "Packing fraction below the rod", phi_center_edge),
    ("f_over_fz", "F/F_z against t̃", f_over_fz),
    ("annulus", "Annulus velocity and packing fraction", annulus),
    ("flow_fields", "Flow fields", flow_fields),
    ("strip_profiles", "Strip velocity profiles", strip_profiles),
    ("momentum", "Momentum of fast and slow grains", momentum),
    ("force_vs_moving_mass", "Force against μ g M_moving", force_vs_moving_mass),
    ("bed_slice", "Slice through the bed", bed_slice),
]
