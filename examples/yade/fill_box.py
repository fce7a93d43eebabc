# Fill a box of four polygon walls with 50 heptagon prisms under the paper's law, and write a run
# directory that heapdip-post reads. Run from any directory:
#   PYTHONPATH=/path/to/heapdip yade -n -x fill_box.py OUT
import sys
from yade_scripts.plugin import AreaOverlap, heptagons, prism, wall_prism

law = AreaOverlap(mu=0.6)  # the paper's material: rho2d 5000 kg/m^2, Y 1e7 N/m, gamma_n 0.5
O.engines = [ForceResetter(), law.engine, NewtonIntegrator(damping=0.0, gravity=(0, -9.81, 0))]
W, H, t = 0.12, 0.10, 0.005  # the box's inner width and height, its walls' thickness (m)
wall_prism([(-W / 2 - t, -t), (W / 2 + t, -t), (W / 2 + t, 0), (-W / 2 - t, 0)])  # floor, top at y = 0
wall_prism([(-W / 2 - t, 0), (-W / 2, 0), (-W / 2, H), (-W / 2 - t, H)])  # left
wall_prism([(W / 2, 0), (W / 2 + t, 0), (W / 2 + t, H), (W / 2, H)])  # right
wall_prism([(-W / 2 - t, H), (W / 2 + t, H), (W / 2 + t, H + t), (-W / 2 - t, H + t)])  # lid
shapes = iter(heptagons("4x4-5.5", 50, seed=1))  # docs/model.md's heptagons
for row, count in enumerate([10, 9, 8, 7, 6, 5, 4, 1]):  # a triangle of 50, 6 mm apart: it slumps to a heap
    for k in range(count):
        prism(next(shapes), x=0.006 * (k - (count - 1) / 2), y=0.0035 + 0.006 * row)
O.dt = law.time_step()  # the paper's rule, 0.1 pi sqrt(m_min / Y)
O.run(int(0.3 / O.dt), True)  # 0.3 s: they fall and come to rest
law.start_averaging()
O.run(int(0.02 / O.dt), True)  # the floor's forces averaged over 0.02 s
print("wrote", law.write_run(sys.argv[1], protocol="layered", note="a triangle of 50 heptagons slumped in a box"))
