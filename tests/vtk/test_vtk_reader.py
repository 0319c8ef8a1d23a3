#!/usr/bin/python3
"""The snapshots of a small run read by VTK's own reader (vtkXMLUnstructuredGridReader, Debian
python3-vtk9): every snapshot's point count, each array's name, components and values (against
an independent parse of the file's text, and the radii against the settled bed as LAMMPS data
from `intrude export-lammps`), the intruder's surface beside them, and the .pvd collections
(one time series with the files' own times).

usage: test_vtk_reader.py INTRUDE_EXECUTABLE TINY_SCENARIO WORK_DIR
"""
import json
import math
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import vtk
from vtk.util.numpy_support import vtk_to_numpy

exe, scenario, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
out = os.path.join(work, "study")
subprocess.run([exe, "run", scenario, "--out", out, "--quiet", "--set", "run.snapshot_depths=[0.0,0.001,0.003]"], check=True)
subprocess.run([exe, "export-lammps", scenario, out, "--out", os.path.join(work, "lammps")], check=True)
summary = json.load(open(os.path.join(out, "summary.json")))
n = summary["n_grains"]
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


# The settled bed's radii by id (LAMMPS data: id type diameter density x y z).
bed_radius = {}
with open(os.path.join(work, "lammps", "bed.data")) as f:
    in_atoms = False
    for line in f:
        if line.startswith("Atoms"):
            in_atoms = True
            continue
        if in_atoms and line.strip() and line.split()[0].isdigit() and len(line.split()) >= 7:
            t = line.split()
            bed_radius[int(t[0]) - 1] = 0.5 * float(t[2])
        elif in_atoms and line.strip() and not line.split()[0].isdigit():
            break
check(len(bed_radius) == n, "bed.data holds %d atoms, the study %d grains" % (len(bed_radius), n))


def text_arrays(path):
    """The file's DataArrays by name, parsed from its text without VTK."""
    text = open(path).read()
    arrays = {}
    for m in re.finditer(r'<DataArray type="(\w+)" Name="(\w+)"(?: NumberOfComponents="(\d)")?[^>]*>\n(.*?)</DataArray>', text, re.S):
        values = [float(v) for v in m.group(4).split()]
        arrays[m.group(2)] = (m.group(1), int(m.group(3) or 1), values)
    return arrays


checked = 0
for run in summary["runs"]:
    d = os.path.join(out, run["dir"])
    snapshots = sorted(f for f in os.listdir(d) if f.startswith("grains_depth_") and f.endswith(".vtu"))
    check(len(snapshots) == 3, "%s: %d snapshots" % (run["dir"], len(snapshots)))
    pvd = ET.parse(os.path.join(d, "grains.pvd")).getroot()
    listed = {ds.get("file"): float(ds.get("timestep")) for ds in pvd.iter("DataSet")}
    check(sorted(listed) == snapshots, "%s: grains.pvd lists %s" % (run["dir"], sorted(listed)))
    times = [listed[s] for s in snapshots]
    check(times == sorted(times), "%s: the times grow with the depth" % run["dir"])
    for name in snapshots:
        path = os.path.join(d, name)
        reader = vtk.vtkXMLUnstructuredGridReader()
        reader.SetFileName(path)
        reader.Update()
        grid = reader.GetOutput()
        check(grid.GetNumberOfPoints() == n, "%s: %d points, %d grains" % (name, grid.GetNumberOfPoints(), n))
        check(grid.GetNumberOfCells() == n, "%s: %d cells" % (name, grid.GetNumberOfCells()))
        time = grid.GetFieldData().GetArray("TimeValue")
        check(time is not None and abs(time.GetValue(0) - listed[name]) <= 1e-15 * max(1.0, listed[name]),
              "%s: its TimeValue is the collection's" % name)
        raw = text_arrays(path)
        pd = grid.GetPointData()
        expected = {"id": 1, "radius": 1, "velocity": 3, "speed": 1}
        names = [pd.GetArrayName(k) for k in range(pd.GetNumberOfArrays())]
        check(sorted(names) == sorted(expected), "%s: arrays %s" % (name, names))
        for array, components in expected.items():
            a = pd.GetArray(array)
            check(a.GetNumberOfComponents() == components, "%s: %s has %d components" % (name, array, a.GetNumberOfComponents()))
            values = vtk_to_numpy(a).reshape(-1).tolist()
            check(values == raw[array][2], "%s: %s as VTK reads it differs from the file's text" % (name, array))
        points = vtk_to_numpy(grid.GetPoints().GetData()).reshape(-1).tolist()
        text_points = re.search(r"<Points>\n<DataArray[^>]*>\n(.*?)</DataArray>", open(path).read(), re.S).group(1).split()
        check(points == [float(v) for v in text_points], "%s: the points as VTK reads them differ from the file's text" % name)
        ids = [int(v) for v in vtk_to_numpy(pd.GetArray("id"))]
        check(sorted(ids) == list(range(n)), "%s: the ids are every grain's once" % name)
        radius = vtk_to_numpy(pd.GetArray("radius"))
        # The snapshot writes 9 significant digits, the LAMMPS data 17.
        check(all(abs(radius[k] - bed_radius[ids[k]]) <= 1e-8 * bed_radius[ids[k]] for k in range(n)),
              "%s: radii are the settled bed's, by id" % name)
        vel = vtk_to_numpy(pd.GetArray("velocity"))
        speed = vtk_to_numpy(pd.GetArray("speed"))
        check(all(abs(math.sqrt(sum(c * c for c in vel[k])) - speed[k]) <= 1e-8 * max(speed[k], 1e-12) for k in range(n)),
              "%s: speed = |velocity|" % name)
        # The intruder's surface at the same instant: within the rod's radius of the axis, its
        # lowest point the tip at the snapshot's depth (to within the step's travel).
        surface = vtk.vtkXMLUnstructuredGridReader()
        surface.SetFileName(path.replace("grains_depth_", "intruder_depth_"))
        surface.Update()
        sp = vtk_to_numpy(surface.GetOutput().GetPoints().GetData())
        depth = float(name[len("grains_depth_"):-4])
        rod_radius = 0.5 * json.load(open(os.path.join(d, "run.json")))["diameter_m"]
        check(abs(max(math.hypot(p[0], p[1]) for p in sp) - rod_radius) <= 1e-8 * rod_radius,
              "%s: the rod's surface lies at its radius" % name)
        tip = min(p[2] for p in sp)
        check(abs(summary["surface_z_m"] - tip - depth) < 2e-4, "%s: the rod's tip at depth %.4f (found %.5f)" % (name, depth, summary["surface_z_m"] - tip))
        check(surface.GetOutput().GetNumberOfCells() > 0, "%s: the surface has triangles" % name)
        checked += 1

check(checked == 3 * len(summary["runs"]), "checked %d snapshots" % checked)

# A plate on a path (tiny_path.toml beside the tiny scenario): each window's stress map as VTK
# reads it, against stress_map.csv's lines for that segment: one quad per patch, its area the
# CSV's, and sigma_n, tau and the contact count the CSV's.
path_out = os.path.join(work, "path")
subprocess.run([exe, "run", os.path.join(os.path.dirname(scenario), "tiny_path.toml"), "--out", path_out, "--quiet"], check=True)
d = os.path.join(path_out, "path")
rows = {}
with open(os.path.join(d, "stress_map.csv")) as f:
    header = f.readline().strip().split(",")
    for line in f:
        r = dict(zip(header, line.strip().split(",")))
        rows.setdefault(int(r["segment"]), []).append(r)
pvd = ET.parse(os.path.join(d, "stress.pvd")).getroot()
listed = {ds.get("file"): float(ds.get("timestep")) for ds in pvd.iter("DataSet")}
check(sorted(listed) == sorted("stress_w%d.vtu" % k for k in rows), "stress.pvd lists %s" % sorted(listed))
stress_checked = 0
for segment, lines in rows.items():
    name = "stress_w%d.vtu" % segment
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(os.path.join(d, name))
    reader.Update()
    grid = reader.GetOutput()
    check(grid.GetNumberOfCells() == len(lines), "%s: %d cells for %d patches" % (name, grid.GetNumberOfCells(), len(lines)))
    time = grid.GetFieldData().GetArray("TimeValue")
    check(time is not None and abs(time.GetValue(0) - listed.get(name, -1.0)) <= 1e-15, "%s: its TimeValue is the collection's" % name)
    cd = grid.GetCellData()
    sigma = vtk_to_numpy(cd.GetArray("sigma_n_Pa"))
    tau = vtk_to_numpy(cd.GetArray("tau_Pa"))
    contacts = vtk_to_numpy(cd.GetArray("contacts"))
    check(cd.GetArray("tau_Pa").GetNumberOfComponents() == 3, "%s: tau has 3 components" % name)
    for k, r in enumerate(lines):
        cell = grid.GetCell(k)
        p = [grid.GetPoint(cell.GetPointId(j)) for j in range(4)]
        u = [p[1][c] - p[0][c] for c in range(3)]
        v = [p[3][c] - p[0][c] for c in range(3)]
        n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
        area = math.sqrt(sum(c * c for c in n))
        check(abs(area - float(r["area_m2"])) <= 1e-6 * float(r["area_m2"]), "%s cell %d: area %g, the CSV's %s" % (name, k, area, r["area_m2"]))
        outward = sum(n[c] * float(r["normal_" + "xyz"[c]]) for c in range(3))
        check(outward > 0.0, "%s cell %d: its corners wind about the outward normal" % (name, k))
        check(sigma[k] == float(r["sigma_n_Pa"]), "%s cell %d: sigma_n %g, the CSV's %s" % (name, k, sigma[k], r["sigma_n_Pa"]))
        check(all(tau[k][c] == float(r["tau_" + "xyz"[c] + "_Pa"]) for c in range(3)), "%s cell %d: tau" % (name, k))
        check(contacts[k] == float(r["contacts"]), "%s cell %d: contacts" % (name, k))
    stress_checked += 1
check(stress_checked == 3, "checked %d stress maps" % stress_checked)
if failures:
    print("\n".join("FAIL: " + f for f in failures))
    sys.exit(1)
print("test_vtk_reader: %d snapshots and %d stress maps read by VTK %s agree with their text, the bed, the CSV and the collections"
      % (checked, stress_checked, vtk.vtkVersion.GetVTKVersion()))
