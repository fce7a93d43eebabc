# -*- coding: utf-8 -*-
"""heapdip: two checks of the area-overlap law in YADE (tests/test_yade.py runs them).

Purpose   normal-force: two prisms (or a prism and the base) held at a prescribed overlap; prints
          the normal force of yade_scripts/area_law.py with YADE's overlap volume and centroid,
          for the test to hold against Y A / l computed independently.
          shear-leak: three prisms resting apart on the base, one pushed sideways; prints the
          tangential force of each base contact after some steps, with heapdip's law and with
          YADE's own Law2_PolyhedraGeom_PolyhedraPhys_Volumetric (which keeps one shear force
          for all contacts in 2023.02a).
Reference docs/model.md "Contact between two polygons"; docs/yade.md.
Run       yade -n -x yade_scripts/law_checks.py normal-force --pose x1 y1 th1 x2 y2 th2
          yade -n -x yade_scripts/law_checks.py shear-leak
          The last line printed is "HEAPDIP-CHECK {json}".
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(sys.argv[0]))))

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402

from heapcore.particles import generate  # noqa: E402
from yade_scripts.yade_engine import YadeHeap  # noqa: E402

# --- parameters ---------------------------------------------------------------------------------
ap = argparse.ArgumentParser(prog="law_checks.py")
ap.add_argument("check", choices=("normal-force", "shear-leak"))
ap.add_argument("--pose", type=float, nargs=6, default=(0.0, 0.01, 0.3, 0.0038, 0.0105, 1.1),
                help="x1 y1 theta1 x2 y2 theta2 (m, rad) of two 4x5 heptagons (seed 1)")
ap.add_argument("--Y", type=float, default=1e7)
ap.add_argument("--mu", type=float, default=0.6)
ap.add_argument("--thickness", type=float, default=0.005)
ap.add_argument("--settle", type=float, default=0.3, help="shear-leak: settling before the push, s")
args = ap.parse_args(sys.argv[1:])
G = globals()
RHO2D, G_ACC, GAMMA_N = 5000.0, 9.81, 0.5


def _config(g):
    """The checks' YADE config: the cgal contact engine under gravity g (m/s^2)."""
    from yade_scripts.heap_config import YadeHeapConfig
    return YadeHeapConfig(rho2d=RHO2D, Y=args.Y, mu=args.mu, gamma_n=GAMMA_N, g=g, thickness=args.thickness,
                          contact="cgal", force_point="centroid")


def report(d):
    print("HEAPDIP-CHECK " + json.dumps(d))
    sys.stdout.flush()
    os._exit(0)


def normal_force():
    """Both bodies held still: from the second step of the contact on A_prev = A, so the
    damping is zero and F_n = Y A / l exactly (the collider finds the pair in step 1)."""
    parts = generate("4x5", 2, 1)
    heap = YadeHeap(parts, _config(0.0), 1e-6, 1e-3, G)
    x1, y1, t1, x2, y2, t2 = args.pose
    for x, y, th in ((x1, y1, t1), (x2, y2, t2)):
        heap.activate(x, y, th, 0.0, 0.0, 0.0, 0.0)
    for bid in heap.ids:
        O.bodies[bid].state.blockedDOFs = "xyzXYZ"  # noqa: F821 (YADE builtin)
    heap.run(5)
    pairs = [dict(zip(("i", "j", "sx", "sy", "nx", "ny", "fn", "ft"), p)) for p in heap.law.pairs]
    base = [dict(zip(("i", "sx", "fn", "ft"), b)) for b in heap.law.base]
    report({"pairs": pairs, "base": base, "positions": heap.positions().tolist(),
            "vertices": [parts.vertices[k].tolist() for k in range(2)]})


def flat_on_base(verts):
    """(theta, y): the turn that puts the polygon's edge nearest to its centroid flat at the
    bottom, and the height of the centroid that leaves a gap of 10 um under that edge."""
    best = None
    for k in range(len(verts)):
        (ax, ay), (bx, by) = verts[k], verts[(k + 1) % len(verts)]
        ex, ey = bx - ax, by - ay
        d = abs(ax * ey - ay * ex) / math.hypot(ex, ey)  # distance of the edge's line
        if best is None or d < best[0]:
            best = (d, math.atan2(-ex, ey))  # direction of the outward normal (ey, -ex)
    d, normal_angle = best
    return -0.5 * math.pi - normal_angle, d + 1e-5


def shear_leak():
    """Three prisms apart on the base, settled (flat side down, 0.3 s); the middle one is given 0.05 m/s along x and
    slides (it stops after v / (mu g) = 8.5 ms); 40 steps later the tangential force of each base
    contact is read, with heapdip's law and with YADE's own."""
    parts = generate("4x5", 3, 1)
    dt = 2e-5
    out = {}
    heap = YadeHeap(parts, _config(G_ACC), dt, 1e-3, G)
    poses = [flat_on_base(parts.vertices[k]) for k in range(3)]
    for k, x in enumerate((-0.01, 0.0, 0.01)):
        heap.activate(x, poses[k][1], poses[k][0], 0.0, 0.0, 0.0, 0.0)
    heap.run(round(args.settle / dt))
    O.bodies[heap.ids[1]].state.vel = Vector3(0.05, 0.0, 0.0)  # noqa: F821
    heap.run(40)
    base = {b[0]: (b[2], b[3]) for b in heap.law.base}
    out["heapdip"] = {"fn": [base[k][0] for k in range(3)], "ft": [base[k][1] for k in range(3)],
                      "vx": [float(v) for v in heap.velocities()[:, 0]]}

    # the same with YADE's own law (friction and stiffness in the material, contact damping off)
    O.reset()  # noqa: F821
    mat = PolyhedraMat(density=RHO2D / args.thickness, young=2e9, poisson=0.3,  # noqa: F821
                       frictionAngle=math.atan(args.mu))
    O.materials.append(mat)  # noqa: F821
    from yade import polyhedra_utils, utils
    O.bodies.append(utils.wall(0.0, axis=1, sense=0, material=mat))  # noqa: F821
    ids = []
    for k, x in enumerate((-0.01, 0.0, 0.01)):
        th, y = poses[k]
        c, s = math.cos(th), math.sin(th)
        v = [Vector3(c * px - s * py + x, s * px + c * py + y, z)  # noqa: F821
             for z in (-args.thickness / 2, args.thickness / 2) for px, py in parts.vertices[k]]
        b = polyhedra_utils.polyhedra(mat, v=v, fixed=False)
        b.state.blockedDOFs = "zXY"
        ids.append(O.bodies.append(b))  # noqa: F821
    O.engines = [ForceResetter(),  # noqa: F821
                 InsertionSortCollider([Bo1_Polyhedra_Aabb(), Bo1_Wall_Aabb()], verletDist=1e-3),  # noqa: F821
                 InteractionLoop([Ig2_Wall_Polyhedra_PolyhedraGeom()],  # noqa: F821
                                 [Ip2_PolyhedraMat_PolyhedraMat_PolyhedraPhys()],  # noqa: F821
                                 [Law2_PolyhedraGeom_PolyhedraPhys_Volumetric()]),  # noqa: F821
                 NewtonIntegrator(damping=0.5, gravity=(0, -G_ACC, 0))]  # noqa: F821
    O.dt = 2e-6  # noqa: F821
    O.run(round(0.05 / 2e-6), True)  # noqa: F821
    O.bodies[ids[1]].state.vel = Vector3(0.05, 0.0, 0.0)  # noqa: F821
    O.run(40, True)  # noqa: F821
    ft = []
    for bid in ids:
        I = O.interactions[0, bid]  # noqa: F821
        ft.append(float(I.phys.shearForce.norm()))
    out["yade_law"] = {"ft": ft}
    report(out)


{"normal-force": normal_force, "shear-leak": shear_leak}[args.check]()
