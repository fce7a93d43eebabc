"""The configuration of parts (issue 36, item 2): every parameter in one part, each part checked
by its own function, TOML tables named after the parts, and the flat files written before them
still read."""
from dataclasses import fields

import pytest

from heapcore.config import (ENGINE_PART, PART_CHECKS, PARTS, ConfigError, RunConfig, part_of, validate)
from heapcore.ensemble import expand
from yade_scripts.heap_config import YadeHeapConfig


def test_every_parameter_is_in_one_part_and_every_part_has_its_check():
    listed = [f for _, names in PARTS.values() for f in names]
    assert sorted(listed) == sorted(f.name for f in fields(RunConfig)) and len(listed) == len(set(listed))
    assert set(PART_CHECKS) == set(PARTS)
    assert [f.name for f in fields(YadeHeapConfig) if part_of(f.name) == ENGINE_PART] == ["contact", "thickness"]


# one bad value per part, refused by that part's own check
BAD = {"heap": ("n", 0, "n = 0 must be a positive integer"), "material": ("mu", 11.0, "mu = 11.0 must lie in"),
       "law": ("law", "hgm2099", "is not one of the readings"),
       "release": ("layer_angle_deg", 95.0, "layer_angle_deg = 95.0 must lie in (0, 90)"),
       "settle": ("settle_ke", -1.0, "settle_ke = -1.0 must be a positive number"),
       "numerics": ("integrator", "euler", "is not one of this engine's"),
       "guard": ("max_overlap", 2.0, "max_overlap = 2.0 must lie in (0, 1]"),
       "output": ("snapshot_every", 0.001, "snapshot_every = 0.001 s must be 0 (none)")}


# the parts whose checks read another part: the release's bound on the particles' size, the
# numerics' time-step limit under the law's reading
READS = {"release": ("heap",), "numerics": ("law",)}


@pytest.mark.parametrize("part", list(PARTS))
def test_each_part_refuses_its_own_bad_value(part):
    name, value, message = BAD[part]
    assert part_of(name) == part
    cfg = RunConfig()
    setattr(cfg, name, value)
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(")", r"\)").replace("[", r"\[")):
        PART_CHECKS[part](cfg)
    with pytest.raises(ConfigError):
        validate(cfg)
    for other, check in PART_CHECKS.items():  # the others do not look at it, but for those built on it
        if other != part and part not in READS.get(other, ()):
            check(cfg)


def test_a_toml_of_parts_reads_as_the_flat_one_before_it(tmp_path):
    flat = tmp_path / "flat.toml"
    flat.write_text('n = 30\nmu = 0.3\ndrop_height = 0.2\nsettle_max_time = 1.0\n')
    parts = tmp_path / "parts.toml"
    parts.write_text('[heap]\nn = 30\n[material]\nmu = 0.3\n[release]\ndrop_height = 0.2\n'
                     '[settle]\nsettle_max_time = 1.0\n')
    assert RunConfig.from_toml(parts) == RunConfig.from_toml(flat) != RunConfig()


@pytest.mark.parametrize("text, message", [
    ('[material]\nn = 3\n', "key 'n' belongs in [heap], not [material]"),
    ('[material]\nmuu = 3\n', "unknown key 'muu' in [material]"),
    ('mu = 0.3\n[material]\nmu = 0.4\n', "key 'mu' given twice"),
    ('nonsense = 1\n', "unknown key 'nonsense'"),
])
def test_a_key_out_of_its_part_is_one_line_naming_the_file(tmp_path, text, message):
    f = tmp_path / "c.toml"
    f.write_text(text)
    with pytest.raises(ConfigError, match=f"c.toml: {message.replace('[', '.').replace(']', '.')}"):
        RunConfig.from_toml(f)


def test_a_sweep_takes_the_parts_tables_and_yades_own(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text(f'[sweep]\nout = "{tmp_path / "runs"}"\nseeds = [1]\n[base.settle]\nsettle_max_time = 1.0\n'
                 '[[config]]\nname = "a"\nn = 20\n[config.material]\nmu = 0.3\n'
                 '[[config]]\nname = "y"\nengine = "yade"\n[config.own]\nthickness = 0.004\n'
                 '[config.material]\nmu = 0.4\n')
    a, y = expand(f)
    assert (a.cfg.n, a.cfg.mu, a.cfg.settle_max_time) == (20, 0.3, 1.0)
    assert (y.cfg.thickness, y.cfg.mu, y.cfg.settle_max_time) == (0.004, 0.4, 1.0)
    f.write_text(f'[sweep]\nout = "{tmp_path / "runs"}"\nseeds = [1]\n[[config]]\nname = "a"\n'
                 '[config.release]\nmu = 0.3\n')
    with pytest.raises(ConfigError, match=r"config 'a': key 'mu' belongs in \[material\], not \[release\]"):
        expand(f)
