# One moving wall: a plate under three regular heptagons resting on an edge moves up at 0.02 m/s
# and sideways at 0.01 m/s and carries them along (the energy guard counts the plate's work as
# energy brought in). Run from any directory:
#   PYTHONPATH=/path/to/heapdip yade -n -x moving_wall.py
import json, math, sys
from yade_scripts.plugin import AreaOverlap, prism, wall_prism

R = 0.0025  # m, the heptagons' circumradius; an edge flat at the bottom
corners = [(R * math.cos(a), R * math.sin(a)) for a in
           (-math.pi / 2 + math.pi / 7 + 2 * math.pi * k / 7 for k in range(7))]
law = AreaOverlap(mu=0.6)
O.engines = [ForceResetter(), law.engine, NewtonIntegrator(damping=0.0, gravity=(0, -9.81, 0))]
plate = wall_prism([(-0.05, -0.005), (0.05, -0.005), (0.05, 0.0), (-0.05, 0.0)])  # top at y = 0
ids = [prism(corners, x=0.01 * k, y=R * math.cos(math.pi / 7)) for k in (-1, 0, 1)]
O.dt = law.time_step()
O.run(int(0.05 / O.dt), True)  # come to rest on the plate
O.bodies[plate].state.vel = Vector3(0.01, 0.02, 0)  # YADE moves the fixed plate at its velocity
p0, r0 = O.bodies[plate].state.pos, [O.bodies[i].state.pos for i in ids]
O.run(int(0.2 / O.dt), True)
p1, r1 = O.bodies[plate].state.pos, [O.bodies[i].state.pos for i in ids]
print(json.dumps({"plate_m": [p1[0] - p0[0], p1[1] - p0[1]],
                  "moved_m": [[b[0] - a[0], b[1] - a[1]] for a, b in zip(r0, r1)],
                  "wall_work_J": law.model.wall_work, "plate_force_N": law.wall_force(plate)}))
sys.stdout.flush()
