# Checkpoint and resume a scene of the plugin: MODE "straight" runs 2 x STEPS and prints the
# positions; "save" runs STEPS and writes CHECKPOINT; "resume" loads it and runs STEPS more.
#   PYTHONPATH=/path/to/heapdip yade -n -x resume_box.py MODE STEPS CHECKPOINT
import json, sys
from yade_scripts.plugin import AreaOverlap, heptagons, prism, wall_prism

mode, steps, path = sys.argv[1], int(sys.argv[2]), sys.argv[3]
if mode == "resume":
    law = AreaOverlap.resume(path)
else:
    law = AreaOverlap(mu=0.6)
    O.engines = [ForceResetter(), law.engine, NewtonIntegrator(damping=0.0, gravity=(0, -9.81, 0))]
    wall_prism([(-0.02, -0.005), (0.02, -0.005), (0.02, 0.0), (-0.02, 0.0)])
    law.half_plane((-0.015, 0.0), (1.0, 0.0))
    law.half_plane((0.015, 0.0), (-1.0, 0.0))
    for k, v in enumerate(heptagons("4x4-5.5", 12, seed=3)):
        prism(v, x=-0.01 + 0.006 * (k % 4), y=0.004 + 0.006 * (k // 4))
    O.dt = law.time_step()
    O.run(steps, True)
    if mode == "save":
        law.save(path)
        print(json.dumps({"saved": path}))
        sys.stdout.flush()
        import os
        os._exit(0)
O.run(steps, True)
print(json.dumps({"iter": O.iter, "pos": [[repr(O.bodies[i].state.pos[0]), repr(O.bodies[i].state.pos[1])]
                                         for i in law.ids]}))
sys.stdout.flush()
