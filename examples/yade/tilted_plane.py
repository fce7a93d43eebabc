# A heptagon on a plane tilted by alpha (gravity tilted instead: the plane stays y = 0): does it
# stay, slide or roll? Prints one JSON line per (alpha, mu). Run from any directory:
#   PYTHONPATH=/path/to/heapdip yade -n -x tilted_plane.py 10:0.2 20:0.9 ...   (alpha in deg : mu)
import json, math, sys
from yade_scripts.plugin import AreaOverlap, prism

R = 0.0025  # m, the circumradius of a regular heptagon; it tips over its edge at 180/7 = 25.7 deg
corners = [(R * math.cos(a), R * math.sin(a)) for a in
           (-math.pi / 2 + math.pi / 7 + 2 * math.pi * k / 7 for k in range(7))]  # an edge flat at the bottom
for case in sys.argv[1:]:
    alpha, mu = (float(s) for s in case.split(":"))
    O.reset()
    law = AreaOverlap(mu=mu)
    law.half_plane(point=(0, 0), normal=(0, 1))  # the plane
    a = math.radians(alpha)
    O.engines = [ForceResetter(), law.engine,
                 NewtonIntegrator(damping=0.0, gravity=(9.81 * math.sin(a), -9.81 * math.cos(a), 0))]
    b = prism(corners, x=0.0, y=R * math.cos(math.pi / 7))  # resting on its bottom edge
    O.dt = law.time_step()
    O.run(int(0.2 / O.dt), True)
    st = O.bodies[b].state
    turned = law.model.positions()[0, 2]
    print(json.dumps({"alpha_deg": alpha, "mu": mu, "dx_m": st.pos[0], "turn_rad": turned,
                      "energy_in_J": law.model.state.energy_in}))
sys.stdout.flush()
