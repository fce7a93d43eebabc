"""A run's configuration: what its heaps share whatever the seed, as a label for people and a
key for the studies (``configuration``). Runs of one key form one group of a study.

Every run.json says the engine, the protocol, the particles, the material, g, the release and
the time step; the engine adds what sets its own runs apart (``SweepEngine.configuration_parts``:
refsolver's integrator and a time step off its default, YADE's contact engine), so this module
names no engine. ``heapcore.contract.write_run`` records the result in run.json
(``configuration``); it is computed again wherever a run is read, which upgrades the runs
written before it was recorded.
"""
from __future__ import annotations

import hashlib
import json

from heapcore import engines

# the slope at which every layered heap was laid before the slope could be chosen; a fact about
# the heaps already measured, so not taken from refsolver's current default, which may change
DEFAULT_LAYER_ANGLE_DEG = 45.0


def configuration(meta: dict) -> tuple[str, str]:
    """(label, key) of a run's configuration; the key ignores the seed.

    The layered sequence's layers follow from its rule and the particles drawn: the rule and
    its slope are part of the configuration, the widths are not. refsolver's integrator is part
    of it when it is not Gear ("..., leapfrog"); a time step chosen other than the integrator's
    default is in the key (as every time step is) and then in the label too. A slope other than the default
    45 degrees enters the key and the label ("layers at 32 deg"); the default does not, so the
    keys of the heaps measured before the slope was recorded still match.
    """
    parts = {k: v for k, v in meta["particles"].items() if k not in ("seed", "redrawn")}
    release = {k: v for k, v in meta["release"].items() if k != "layers"}
    layers = meta["release"].get("layers")
    label = f"{meta['engine']} {meta['protocol']} {parts.get('spec', parts['shape'])}"
    if layers:
        release["layer_rule"] = layers["rule"] if isinstance(layers, dict) else layers
        angle = (layers if isinstance(layers, dict) else meta["release"]).get("layer_angle_deg")
        if angle is not None and float(angle) != DEFAULT_LAYER_ANGLE_DEG:
            release["layer_angle_deg"] = float(angle)
            label += f", layers at {float(angle):g} deg"
    cfg = {"engine": meta["engine"], "protocol": meta["protocol"], "particles": parts,
           "material": meta["material"], "g": meta["g"], "release": release,
           "time_step": _time_step(meta)}
    if meta.get("base_material"):  # a base with a friction of its own (refsolver 0.4 and later)
        cfg["base_material"] = meta["base_material"]
        label += f", base mu {meta['base_material']['mu']:g}"
    if meta["release"].get("source_gap_m"):  # not the paper's source: always named
        label += f", source {meta['release']['source_gap_m']:g} m above the heap"
    if meta["material"].get("rocking_damping"):  # not the paper's law: always named
        label += f", rocking damping {meta['material']['rocking_damping']:g}"
    if meta["material"].get("law"):  # not the paper's law as printed: always named
        label += f", law {meta['material']['law']['label']}"
    engine = engines.get(meta["engine"])
    if engine is not None:  # what sets the runs of this engine apart (its contact engine, its integrator)
        parts, words = engine.configuration_parts(meta)
        cfg.update(parts)
        label += "".join(f", {w}" for w in words)
    key = hashlib.sha1(json.dumps(cfg, sort_keys=True, default=str).encode()).hexdigest()[:8]
    return label, key


def _time_step(meta: dict):
    """The time-step part of a configuration: an explicit dt (s), or the fraction of the paper's
    rule (runs written before refsolver 0.2 all ran at the rule itself); None for an engine with
    its own rule (LIGGGHTS)."""
    rule = meta.get("dt_rule")
    if rule is None:
        return None
    if meta.get("config", {}).get("dt") is not None:
        return {"dt_s": meta["dt"]}
    return {"fraction_of_paper_rule": rule.get("fraction_of_paper_rule", 1.0)}
