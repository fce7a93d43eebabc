"""The triangle check of a heap's height, angle and count (postprocess.heap_shape). Unit tier."""
import math

import pandas as pd
import pytest

from postprocess.heap_shape import TriangleCheck, heptagon_area, triangle_fill
from postprocess.reference import paper_heap


def _row(engine, protocol, spec, n, seed, height, angle):
    return {"configuration": f"{engine} {protocol} {spec}", "engine": engine, "protocol": protocol,
            "spec": spec, "n_particles": n, "seed": seed, "height_m": height, "angle_deg": angle}


def test_a_triangle_filled_at_a_known_fraction_gives_that_fraction_back():
    h, theta, phi = 0.12, 27.0, 0.8
    area = phi * h ** 2 / math.tan(math.radians(theta))
    assert triangle_fill(area, h, theta) == pytest.approx(phi, rel=1e-12)
    assert triangle_fill(area, h, theta + 5.0) > phi  # steeper flanks, same height: a smaller triangle


def test_a_heap_shaped_like_the_papers_implies_the_papers_height_and_angle():
    """When the heaps here have the paper's height and angle for the paper's count, the fills agree
    and the implied height and angle are the paper's; a taller heap here implies a lower fill."""
    paper = paper_heap("wedge", "4x5")
    each = 1.4e-5  # m^2 per particle
    same = pd.DataFrame([_row("refsolver", "wedge", "4x5", paper["n_particles"], s, paper["height_m"],
                              paper["angle_deg"]) for s in (1, 2)])
    t = TriangleCheck(particle_area=lambda spec, n, seed: each * n).compute(same).table.iloc[0]
    assert t["fill"] == pytest.approx(t["paper_fill"]) and t["fill_se"] == pytest.approx(0.0)
    assert t["height_at_paper_angle_m"] == pytest.approx(paper["height_m"])
    assert t["angle_at_paper_height_deg"] == pytest.approx(paper["angle_deg"])
    taller = same.assign(height_m=1.1 * paper["height_m"])
    t = TriangleCheck(particle_area=lambda spec, n, seed: each * n).compute(taller).table.iloc[0]
    assert t["fill"] == pytest.approx(t["paper_fill"] / 1.21)
    assert t["height_at_paper_angle_m"] == pytest.approx(1.1 * paper["height_m"])


def test_only_polygon_heaps_with_a_heap_of_the_paper_are_checked():
    rows = pd.DataFrame([_row("liggghts", "wedge", "d 3.73-4.38 mm", 2600, 1, 0.13, 28.0),
                         _row("refsolver", "wedge", "3x3", 500, 1, 0.05, 25.0),
                         _row("yade", "layered", "4x4-5.5", 150, 1, 0.038, 33.0)])
    t = TriangleCheck(particle_area=lambda spec, n, seed: 1.3e-5 * n).compute(rows).table
    assert t["configuration"].tolist() == ["yade layered 4x4-5.5"]


def test_the_papers_third_wedge_is_no_triangle_of_its_particles():
    """2000 heptagons of 2-5.5 x 2-5.5 mm cover more than a triangle 8 cm high with 28-degree
    flanks: the paper's numbers for that heap cannot describe a triangular heap."""
    paper = paper_heap("wedge", "2-5.5x2-5.5")
    area = heptagon_area(paper["spec"], paper["n_particles"], seed=1)
    assert 0.017 < area < 0.023  # m^2: about 1e-5 per particle, mean size 3.75 mm
    assert triangle_fill(area, paper["height_m"], paper["angle_deg"]) > 1.5
