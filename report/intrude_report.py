#!/usr/bin/python3
"""intrude report: DIR/analysis/ (docs/analysis-files.md) -> DIR/report/index.html + figures.

    /usr/bin/python3 report/intrude_report.py DIR

Writes DIR/report/index.html and, for every figure, NAME.png (150 dpi) and NAME.pdf; prints the
path of index.html.  Exit code 2 with one line on stderr if DIR/analysis/summary.json is missing
or not valid JSON.  A figure whose input is missing or empty is skipped with a line in the HTML.
Only matplotlib (Agg) and numpy; no physics: every number drawn comes from the analysis files.
"""
import html
import json
import math
import re
import os
import sys
import traceback

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from report_data import Analysis, Skip, num  # noqa: E402
import report_figures as rf  # noqa: E402

E = html.escape


# ------------------------------------------------------------------ number formatting

def _decimals_for(unc):
    """Decimals that show two significant digits of the uncertainty."""
    if unc is None or unc <= 0 or not math.isfinite(unc):
        return None
    return max(0, 1 - int(math.floor(math.log10(unc))))


def fmt_num(v, unc=None):
    if v is None:
        return "&ndash;"
    d = _decimals_for(unc)
    if d is not None:
        return "%.*f" % (min(d, 12), v)
    if v != 0 and (abs(v) >= 1e5 or abs(v) < 1e-3):
        return "%.3g" % v
    return "%.4g" % v


def fmt_pm(v, unc):
    if v is None:
        return "&ndash;"
    if unc is None:
        return fmt_num(v)
    d = _decimals_for(unc)
    if d is None or d > 8 or abs(v) >= 1e6:
        return "%.3g &plusmn; %.2g" % (v, unc)
    return "%.*f &plusmn; %.*f" % (d, v, d, unc)


def is_pending(obj, key=None):
    """A number that waits for tasks not yet done (docs/analysis-files.md, "Partial studies")."""
    if not isinstance(obj, dict):
        return False
    return obj.get("pending") is True or (key is not None and obj.get(key + "_pending") is True)


PENDING = '<span class="na" title="waits for tasks not yet done">pending</span>'


def pass_mark(p):
    if p is True:
        return '<span class="pass" title="pass">&#10003;</span>'
    if p is False:
        return '<span class="fail" title="fail">&#10007;</span>'
    return '<span class="na" title="not determined">&ndash;</span>'


# ------------------------------------------------------------------ HTML pieces

CSS = """
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; max-width: 62em;
       margin: 2em auto; padding: 0 1em; color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { font-size: 1.25em; margin-top: 1.8em; border-bottom: 1px solid #ccc; }
h3 { font-size: 1.05em; margin-bottom: 0.3em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
th { background: #f2f2f2; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
.pass { color: #1a7f37; font-weight: bold; }
.fail { color: #c62828; font-weight: bold; }
.na { color: #888; }
figure { margin: 1.2em 0 2em 0; }
figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: 0.92em; color: #333; }
.skip { color: #a15c00; background: #fff6e5; padding: 0.4em 0.7em; border-left: 3px solid #e0a030; }
.meta { color: #666; font-size: 0.9em; }
"""


def inputs_html(summary):
    inp = summary.get("inputs")
    if not isinstance(inp, dict) or not inp:
        return "<p class=skip>summary.json has no inputs.</p>"
    names = {
        "diameter_m": "rod diameter D (m)", "grain_diameter_m": "grain diameter d (m)",
        "grain_density_kg_m3": "grain density &rho;<sub>g</sub> (kg/m<sup>3</sup>)",
        "friction": "friction coefficient &mu;", "gravity_m_s2": "gravity g (m/s<sup>2</sup>)",
        "phi0": "initial packing fraction &phi;<sub>0</sub>",
        "v_c_definition_m_s": "v<sub>c</sub> = &radic;(2 g d) (m/s)", "source": "source",
    }
    rows = []
    for k, v in inp.items():
        if k == "phi0_uncertainty":
            continue
        label = names.get(k, E(k))
        if k == "phi0":
            val = fmt_pm(num(inp, "phi0"), num(inp, "phi0_uncertainty"))
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            val = fmt_num(float(v))
        elif v is None:
            val = "&ndash;"
        else:
            val = E(str(v))
        rows.append("<tr><td>%s</td><td class=num>%s</td></tr>" % (label, val))
    return "<table><tr><th>input</th><th>value</th></tr>%s</table>" % "".join(rows)


def results_html(summary):
    table = summary.get("table")
    if not isinstance(table, list) or not table:
        return "<p class=skip>summary.json has no results table.</p>"
    out = ["<table><tr><th>quantity</th><th>ours</th><th>paper</th><th>pass</th><th>note</th></tr>"]
    for row in table:
        if not isinstance(row, dict):
            continue
        label = row.get("label") or row.get("quantity") or ""
        q = row.get("quantity")
        lab = E(str(label))
        if q and label and q != label:
            lab += ' <span class=meta>(%s)</span>' % E(str(q))
        ours = PENDING if is_pending(row) else fmt_pm(num(row, "ours"), num(row, "uncertainty"))
        if row.get("paper_text"):
            paper = E(str(row["paper_text"]))
        else:
            paper = fmt_pm(num(row, "paper"), num(row, "paper_uncertainty"))
        p = row.get("pass")
        out.append("<tr><td>%s</td><td class=num>%s</td><td class=num>%s</td><td>%s</td><td>%s</td></tr>"
                   % (lab, ours, paper, pass_mark(p if isinstance(p, bool) else None),
                      E(str(row.get("note") or ""))))
    out.append("</table>")
    return "".join(out)


def speeds_html(summary):
    sp = summary.get("speeds")
    if not isinstance(sp, list) or not sp:
        return ""
    out = ["<table><tr><th>v<sub>0</sub> (m/s)</th><th>realizations</th><th>peak force (N)</th>"
           "<th>peak depth (mm)</th><th>F<sub>qs</sub> at the peak (N)</th>"
           "<th>&alpha; from t&#771; &ge; 1.2 alone</th><th>crossover t&#771;</th>"
           "<th>deepest t&#771;</th></tr>"]
    for s in sp:
        if not isinstance(s, dict):
            continue
        pd = num(s, "peak_depth_m")

        def cell(key, text):
            return PENDING if is_pending(s, key) else text

        out.append("<tr>" + "".join("<td class=num>%s</td>" % c for c in (
            fmt_num(num(s, "v0_m_s")),
            cell("realizations", fmt_num(num(s, "realizations"))),
            cell("peak_force_N", fmt_pm(num(s, "peak_force_N"), num(s, "peak_force_uncertainty_N"))),
            cell("peak_depth_m", fmt_num(pd * 1e3) if pd is not None else "&ndash;"),
            cell("peak_quasi_static_N", fmt_num(num(s, "peak_quasi_static_N"))),
            cell("alpha_late", fmt_pm(num(s, "alpha_late"), num(s, "alpha_late_uncertainty"))),
            cell("crossover_t_tilde", fmt_pm(num(s, "crossover_t_tilde"), num(s, "crossover_t_tilde_uncertainty"))),
            cell("max_t_tilde", fmt_num(num(s, "max_t_tilde"))))) + "</tr>")
    out.append("</table>")
    return "".join(out)


def missing_html(summary):
    """The tasks (index K of intrude run --speed-index K) the analysis still waits for."""
    missing = summary.get("missing_tasks")
    if not isinstance(missing, list) or not missing:
        return ""
    return ('<p class=skip id="missing-tasks">Partial study: %d task%s not done yet (index K of '
            '<code>intrude run --speed-index K</code>): %s. The numbers that need them are shown as pending.</p>'
            % (len(missing), "" if len(missing) == 1 else "s", E(", ".join(str(k) for k in missing))))


# ------------------------------------------------------------------ the same tables as Markdown

def _plain(text):
    """An HTML cell's text as Markdown: entities to characters, no tags, no bar."""
    return html.unescape(re.sub(r"<[^>]+>", "", text)).replace("|", "/")


def results_markdown(summary):
    """report/table.md: the results table and the per-speed table of index.html, the same
    numbers from the same rows, for pages that publish them (docs/results/*.md)."""
    lines = []
    missing = summary.get("missing_tasks")
    if isinstance(missing, list) and missing:
        lines.append("Partial study: %d task%s not done yet (%s); the numbers that need them are pending.\n"
                     % (len(missing), "" if len(missing) == 1 else "s", ", ".join(str(k) for k in missing)))
    table = summary.get("table")
    if isinstance(table, list) and table:
        lines += ["| quantity | ours | paper | pass | note |", "|---|---|---|---|---|"]
        for row in table:
            if not isinstance(row, dict):
                continue
            label = row.get("label") or row.get("quantity") or ""
            ours = "pending" if is_pending(row) else _plain(fmt_pm(num(row, "ours"), num(row, "uncertainty")))
            paper = str(row["paper_text"]) if row.get("paper_text") else _plain(
                fmt_pm(num(row, "paper"), num(row, "paper_uncertainty")))
            p = row.get("pass")
            mark = "pending" if is_pending(row) else {True: "pass", False: "**fail**"}.get(p if isinstance(p, bool) else None, "–")
            lines.append("| %s | %s | %s | %s | %s |" % (_plain(str(label)), ours, _plain(paper), mark,
                                                        _plain(str(row.get("note") or ""))))
    speeds = speeds_html(summary)
    if speeds:
        lines.append("")
        for k, tr in enumerate(re.findall(r"<tr>(.*?)</tr>", speeds)):
            cells = [_plain(c) for c in re.findall(r"<t[hd][^>]*>(.*?)</t[hd]>", tr)]
            lines.append("| " + " | ".join(cells) + " |")
            if k == 0:
                lines.append("|" + "---|" * len(cells))
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------ main

def load_summary(path):
    """The summary, or exit 2 with one line naming the file."""
    try:
        with open(path, encoding="utf-8") as f:
            s = json.load(f)
    except FileNotFoundError:
        fail("%s: missing" % path)
    except (OSError, UnicodeDecodeError) as e:
        fail("%s: cannot be read (%s)" % (path, e))
    except json.JSONDecodeError as e:
        fail("%s: not valid JSON (line %d column %d: %s)" % (path, e.lineno, e.colno, e.msg))
    if not isinstance(s, dict):
        fail("%s: not valid (the top level must be a JSON object)" % path)
    return s


def fail(line):
    sys.stderr.write("intrude report: " + line.replace("\n", " ") + "\n")
    sys.exit(2)


def all_speeds(an):
    v = []
    for s in an.summary.get("speeds") or []:
        x = num(s, "v0_m_s") if isinstance(s, dict) else None
        if x:
            v.append(x)
    for name in ("force_curves.csv", "statistics.csv"):
        try:
            v += an.csv(name).speeds()
        except Skip:
            pass
    return v


def main(argv):
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        sys.stderr.write("usage: intrude_report.py DIR   (DIR contains analysis/)\n")
        return 2 if len(argv) != 2 else 0
    root = argv[1]
    adir = os.path.join(root, "analysis")
    summary = load_summary(os.path.join(adir, "summary.json"))
    outdir = os.path.join(root, "report")
    try:
        os.makedirs(outdir, exist_ok=True)
    except OSError as e:
        fail("%s: cannot be created (%s)" % (outdir, e))

    if summary.get("mode") in ("free-flight", "constant-force"):
        import penetration_report
        print(penetration_report.write(root, summary, outdir))
        return 0
    an = Analysis(adir, summary)
    st = rf.Style(all_speeds(an))
    blocks = []
    for k, (name, title, func) in enumerate(rf.FIGURES, 1):
        head = "<h3>Figure %d. %s</h3>" % (k, E(title))
        try:
            fig, cap = func(an, st)
        except Skip as e:
            blocks.append('%s<p class=skip id="%s">Not drawn: %s.</p>' % (head, name, E(str(e))))
            plt.close("all")
            continue
        except Exception as e:  # a malformed input must not take the other figures down
            sys.stderr.write("intrude report: figure %s not drawn: %s\n" % (name, e))
            traceback.print_exc(limit=3, file=sys.stderr)
            blocks.append('%s<p class=skip id="%s">Not drawn: %s: %s.</p>'
                          % (head, name, E(type(e).__name__), E(str(e))))
            plt.close("all")
            continue
        fig.savefig(os.path.join(outdir, name + ".png"), dpi=150)
        # No creation date: the same analysis gives the same bytes.
        fig.savefig(os.path.join(outdir, name + ".pdf"), metadata={"CreationDate": None})
        plt.close(fig)
        blocks.append('<figure id="%s">%s<img src="%s.png" alt="%s"><figcaption>%s '
                      '<a href="%s.pdf">PDF</a>.</figcaption></figure>'
                      % (name, head, name, E(title), cap, name))

    src = (summary.get("inputs") or {}).get("source") if isinstance(summary.get("inputs"), dict) else None
    page = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>intrude report: %(dir)s</title>
<style>%(css)s</style></head><body>
<h1>intrude report</h1>
<p class=meta>Study <code>%(dir)s</code>%(src)s. Drawn from the files in
<code>analysis/</code> (see docs/analysis-files.md). Reference: Roth, Han &amp; Jaeger,
Phys. Rev. Lett. (2021), &ldquo;Intrusion into granular media beyond the quasi-static regime&rdquo;.</p>
%(missing)s
<h2>Inputs</h2>
%(inputs)s
<h2>Our numbers against the paper's</h2>
%(table)s
<p class=meta>&#10003; within the pass range, &#10007; outside it, &ndash; not determined%(pending_note)s.</p>
%(speeds)s
<h2>Figures</h2>
%(figs)s
</body></html>
""" % {"dir": E(os.path.basename(os.path.abspath(root))), "css": CSS,
       "src": (", source: " + E(str(src))) if src else "",
       "missing": missing_html(summary),
       "pending_note": ", pending: waits for tasks not done yet" if summary.get("missing_tasks") else "",
       "inputs": inputs_html(summary), "table": results_html(summary),
       "speeds": ("<h3>Per speed</h3>" + speeds_html(summary)) if speeds_html(summary) else "",
       "figs": "\n".join(blocks)}
    index = os.path.join(outdir, "index.html")
    with open(index, "w", encoding="utf-8") as f:
        f.write(page)
    with open(os.path.join(outdir, "table.md"), "w", encoding="utf-8") as f:
        f.write(results_markdown(summary))
    print(index)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
