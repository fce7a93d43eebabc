# -*- coding: utf-8 -*-
"""heapdip: check that YADE can build heapdip's particles.

Purpose   Imports heapdip's numpy-only modules under YADE's own Python (heapcore.particles,
          heapcore.contract), builds the shared heptagons as prisms extruded in z with
          polyhedra_utils.polyhedra, and compares YADE's volume and moment of inertia about z
          with the 2D values of the generator (V = A t, I_z = rho3D t J).
Reference Matuttis, Granular Matter 1998, Sec. 3.1; docs/model.md "Particles".
Run       yade -n -x yade_scripts/env_check.py [--spec 4x4-5.5] [--n 5] [--seed 1]
          (from the repository root; no PYTHONPATH needed). The last line printed is
          "HEAPDIP-ENV {json}".
"""
import argparse
import json
import os
import sys

# YADE runs scripts with __file__ set to its own binary: find the repository from argv[0].
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(sys.argv[0]))))

import numpy as np  # noqa: E402
from yade import polyhedra_utils  # noqa: E402

from heapcore.contract import CONTRACT_VERSION  # noqa: E402
from heapcore.particles import generate  # noqa: E402

# --- parameters (override on the command line) ---------------------------------------------
ap = argparse.ArgumentParser(prog="env_check.py")
ap.add_argument("--spec", default="4x4-5.5", help="particle spec, mm (docs/model.md)")
ap.add_argument("--n", type=int, default=5, help="number of particles")
ap.add_argument("--seed", type=int, default=1)
ap.add_argument("--rho2d", type=float, default=5000.0, help="2D density, kg/m^2")
ap.add_argument("--thickness", type=float, default=0.005, help="prism thickness t, m")
args = ap.parse_args(sys.argv[1:])

# --- setup ------------------------------------------------------------------------------------
parts = generate(args.spec, args.n, args.seed)
rho3d = args.rho2d / args.thickness
mat = PolyhedraMat(density=rho3d, young=1e7, poisson=0.3, frictionAngle=0.0)  # noqa: F821 (YADE builtin)
rows = []
for i in range(len(parts)):
    v2 = parts.vertices[i] + (0.02 * i, 0.0)
    prism = [Vector3(x, y, z) for z in (0.0, args.thickness) for x, y in v2]  # noqa: F821
    b = O.bodies[O.bodies.append(polyhedra_utils.polyhedra(mat, v=prism, fixed=False))]  # noqa: F821
    inertia = [b.state.inertia[k] for k in range(3)]
    iz_expected = rho3d * args.thickness * parts.inertia_per_density[i]
    rows.append({
        "volume_rel_err": abs(b.shape.GetVolume() - parts.area[i] * args.thickness)
                          / (parts.area[i] * args.thickness),
        "mass_rel_err": abs(b.state.mass - args.rho2d * parts.area[i]) / (args.rho2d * parts.area[i]),
        "inertia_z_rel_err": min(abs(I - iz_expected) for I in inertia) / iz_expected,
    })
report = {
    "yade_version": version,  # noqa: F821 (YADE builtin)
    "python": sys.version.split()[0],
    "numpy": np.__version__,
    "contract_version": CONTRACT_VERSION,
    "n": len(parts),
    "max_volume_rel_err": max(r["volume_rel_err"] for r in rows),
    "max_mass_rel_err": max(r["mass_rel_err"] for r in rows),
    "max_inertia_z_rel_err": max(r["inertia_z_rel_err"] for r in rows),
}
print("HEAPDIP-ENV " + json.dumps(report))
