"""The frame of one contact and the law's response in it, shared by every kind of contact: two
particles, a particle and the base, a particle and a wall (docs/model.md, "Contact between two
polygons" and "Walls"; paper A.3-A.5). Plain Python functions of scalars, as
``polycontact.contact_law``: ``polycontact.forces`` compiles them with numba, and adds
``respond`` (the law at S, the force on the second body and the rocking couple), the one call
of the law that every compiled contact makes.

- ``outline_frame``: the normal and the chord's middle of an overlap of two outlines (two
  particles, a particle and a polygon wall);
- ``force_point``: S, the chord's middle (the paper) or the overlap's centroid (the later code);
- ``rocking_couple``: the couple of the normal dashpot spread along the chord;
- the columns of an output row (``COLUMNS``), by name.

Sign conventions: n points from body i to body j (from a wall or the base into the particle);
t is n turned by +90 degrees; the force on j is F_n n - F_t t.
"""
import math

FORCE_POINT_CHORD = 0  # S = middle of the chord (the paper)
FORCE_POINT_CENTROID = 1  # S = centroid of the overlap polygon (the later book code)

# an output row of a contact: what the engines write for every contact (pairs, base, walls)
COL_A, COL_FT_EL, COL_FN, COL_FT, COL_SX, COL_SY, COL_NX, COL_NY, COL_FX, COL_FY, COL_COUPLE = range(11)
COLUMNS = ("A", "ft_el", "fn", "ft", "sx", "sy", "nx", "ny", "fx", "fy", "couple")


def outline_frame(ox, oy, x1, y1, x2, y2, n_cross, fallback_x, fallback_y, toward_x, toward_y):
    """The unit normal and the chord's middle of an overlap of two outlines.

    ox, oy: the overlap's centroid (m); (x1, y1), (x2, y2): where the outlines cross (m);
    n_cross: how many times they do. With two crossings or more the normal is the chord's,
    (-(y2 - y1), x2 - x1); without (one outline inside the other) it is (fallback_x, fallback_y)
    and S the centroid. The normal is turned to point along (toward_x, toward_y). Returns (ok,
    nx, ny, sx, sy); ok is False for a normal of zero length."""
    if n_cross >= 2:
        nx, ny = -(y2 - y1), x2 - x1
        sx, sy = 0.5 * (x1 + x2), 0.5 * (y1 + y2)
    else:
        nx, ny = fallback_x, fallback_y
        sx, sy = ox, oy
    norm = math.sqrt(nx * nx + ny * ny)
    if norm == 0.0:
        return False, 0.0, 0.0, sx, sy
    nx /= norm
    ny /= norm
    if nx * toward_x + ny * toward_y < 0.0:
        nx, ny = -nx, -ny
    return True, nx, ny, sx, sy


def force_point(sx, sy, ox, oy, which):
    """S: the chord's middle (sx, sy) for FORCE_POINT_CHORD, the overlap's centroid (ox, oy) for
    FORCE_POINT_CENTROID (m)."""
    if which == FORCE_POINT_CENTROID:
        return ox, oy
    return sx, sy


def rocking_couple(rocking, gamma_n, m_red, Y, inv_l, chord, d_omega, inv_inertia, dt):
    """The couple (N m) on body j of the normal dashpot spread evenly along the chord, against
    the relative rotation d_omega = omega_j - omega_i (rad/s); an extension of the paper's law
    (docs/refsolver.md, "Rocking damping"), off at rocking = 0.

    The paper damps the overlap's rate, gamma_n sqrt(m Y) (dA/dt) / l at one point. dA/dt is the
    normal relative velocity integrated along the chord, so a rocking about the force point
    (the relative velocity -d_omega s at a distance s along the chord) leaves it unchanged and
    is not damped. The same dashpot per unit length, gamma_n sqrt(m Y) / l, spread along the
    chord of length L (m) gives the couple -gamma_n sqrt(m Y) / l d_omega L^3 / 12; ``rocking``
    scales it (1: that dashpot).

    A dashpot only slows a motion: the couple is cut to the one that would take half the relative
    rotation away in one step dt (s), d_omega / (2 dt inv_inertia), with inv_inertia = 1/I_i +
    1/I_j (1/kg m^2; 1/I for a wall). Uncut, an explicit step overshoots (reverses the rotation)
    once the damping rate exceeds 1 / dt and grows without bound past 2 / dt.
    """
    couple = -rocking * gamma_n * math.sqrt(m_red * Y) * inv_l * d_omega * chord * chord * chord / 12.0
    most = abs(d_omega) / (2.0 * dt * inv_inertia)
    return max(-most, min(most, couple))
