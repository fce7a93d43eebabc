"""Sites of a triangular heap on a hexagonal lattice, for the benchmarks (numpy only: the YADE
benchmark uses it too)."""
import math

import numpy as np


def triangle_sites(n: int, spacing: float, angle_deg: float = 30.0) -> np.ndarray:
    """(n, 2) lattice sites (m) filling a triangle of flank angle angle_deg on the base y = 0,
    bottom row at half a spacing, rows sqrt(3)/2 spacings apart, filled from the bottom. The
    sites are those of one hexagonal lattice (x = (i + j/2) spacing in row j), so no two lie
    closer than ``spacing``."""
    dy = spacing * math.sqrt(3) / 2
    tan_a = math.tan(math.radians(angle_deg))
    half = math.sqrt(n * spacing * dy / tan_a)  # half-width of a triangle holding about n sites
    while True:
        sites = []
        for j in range(int(half * tan_a / dy) + 1):
            y = 0.5 * spacing + j * dy + 1e-5
            width = half - y / tan_a
            shift = 0.5 * spacing * (j % 2)
            i = np.arange(math.ceil((-width - shift) / spacing), math.floor((width - shift) / spacing) + 1)
            sites += [(x, y) for x in i * spacing + shift]
        if len(sites) >= n:
            return np.array(sites[:n])
        half *= 1.05
