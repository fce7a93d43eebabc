# Particles added while the scene runs: a PyRunner drops a heptagon from 3 cm every 2000 steps
# onto a half-plane; the law takes each up at the step after it appears. Run from any directory:
#   PYTHONPATH=/path/to/heapdip yade -n -x pour.py [N]
import json, sys
from yade_scripts.plugin import AreaOverlap, heptagons, prism

n = int(sys.argv[1]) if len(sys.argv) > 1 else 6
law = AreaOverlap(mu=0.6)
law.half_plane((0, 0), (0, 1))
O.engines = [ForceResetter(), law.engine, NewtonIntegrator(damping=0.0, gravity=(0, -9.81, 0)),
             PyRunner(command="pour()", iterPeriod=2000)]
shapes = heptagons("4x4-5.5", n, seed=4)


def pour():
    if 0 < O.iter and len(O.bodies) < n:
        prism(shapes[len(O.bodies)], x=0.0, y=0.03)


prism(shapes[0], x=0.0, y=0.004)
O.dt = law.time_step()
O.run(2000 * (n + 1), True)
pos = law.model.positions()
print(json.dumps({"n": len(law.ids), "ymax_m": float(pos[:, 1].max()), "error": law.error}))
sys.stdout.flush()
