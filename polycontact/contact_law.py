"""The contact law of the paper's model for one contact and its kinematics (docs/model.md "Contact
between two polygons" and "Two readings of the contact law"; paper A.3-A.5), as plain Python
functions of scalars.

Normal: F_el = Y A / l with 1/l = (1/l1 + 1/l2) / length_factor; damping F_d = gamma_n
sqrt(m_red Y) (dA/dt) / l with dA/dt = (A - A_prev) / dt from the last accepted step, cut so
that F_d >= -F_el (a contact never pulls) and, with approach_cap > 0, F_d <= approach_cap F_el.
Tangential, at the force point S: the spring F_t,el = F_t,el,prev + Y_t v_t dt with Y_t = 2/7 Y,
the damping c_t sqrt(m_t Y_t) v_t, their sum truncated at mu F_n.

Two readings of these (heapcore.config.LAW_READINGS). The paper as printed (length_factor 1,
no approach cap, c_t = 1, ``spring_cut`` off: only the sum is cut, and the spring is then put on
the Coulomb limit). The author's later code (HGM_DEM_2D, 2014: length_factor 4, approach cap 4,
c_t = 0.25, ``spring_cut`` on: the spring is cut at mu F_n on its own before the damping is
added, the sum is cut again, and only the spring is kept as history). With the paper's values
the arithmetic is the printed law's, bit for bit (a product or quotient by 1.0 is exact).

math only: ``polycontact.forces`` compiles it with numba, YADE's scripts call it as it is.
"""
import math


# the switches of the paper's reading, in contact_law's order (damping_t, spring_cut, length_factor,
# approach_cap): for a caller with the paper's law as printed (YADE's cgal engine)
PAPER_SWITCHES = (1.0, False, 1.0, 0.0)


def contact_law(A, A_prev, ft_prev, l1, l2, m_red, m_t, vt, Y, Yt, gamma_n, mu, dt,
                damping_t, spring_cut, length_factor, approach_cap):
    """Normal and tangential force magnitudes of one contact.

    A, A_prev: overlap area now and at the last accepted step (m^2); ft_prev: the elastic
    tangential force of the last accepted step (N); l1, l2: distances of S from the centres of
    mass (m; l2 = inf for the half-plane base); m_red, m_t: reduced and tangential mass (kg);
    vt: relative tangential velocity at S (m/s); Y, Yt: normal and tangential stiffness (N/m);
    dt: s. The reading's switches (the paper's: PAPER_SWITCHES): damping_t, the prefactor c_t of the
    tangential damping; spring_cut, whether the spring is cut at mu F_n on its own and kept as
    it is when the sum slips; length_factor, l = length_factor l1 l2 / (l1 + l2); approach_cap,
    the largest normal damping force on approach in units of F_el (0: none).
    Returns (F_n, F_t, new elastic F_t), in N.
    """
    inv_l = (1.0 / l1 + (0.0 if math.isinf(l2) else 1.0 / l2)) / length_factor
    f_el = Y * A * inv_l
    f_d = gamma_n * math.sqrt(m_red * Y) * (A - A_prev) / dt * inv_l
    if f_d < -f_el:
        f_d = -f_el
    if approach_cap > 0.0 and f_d > approach_cap * f_el:
        f_d = approach_cap * f_el
    fn = f_el + f_d
    limit = mu * fn
    ft_el = ft_prev + Yt * vt * dt
    if spring_cut and abs(ft_el) > limit:
        ft_el = limit if ft_el > 0.0 else -limit
    ft = ft_el + damping_t * math.sqrt(m_t * Yt) * vt
    if abs(ft) > limit:
        ft = limit if ft > 0.0 else -limit
        if not spring_cut:
            ft_el = ft
    return fn, ft, ft_el


def pair_kinematics(rix, riy, rjx, rjy, vxi, vyi, wi, vxj, vyj, wj, nx, ny, mi, mj, Ii, Ij):
    """A contact of bodies i and j at S: lever arms r_i = S - x_i, r_j = S - x_j (m); the
    bodies' velocities (m/s) and spins (rad/s); the unit normal (nx, ny) from i to j; masses (kg)
    and moments of inertia (kg m^2). Returns (l1, l2 (m), v_t (m/s), m_red, m_t (kg))."""
    l1 = math.sqrt(rix * rix + riy * riy)
    l2 = math.sqrt(rjx * rjx + rjy * rjy)
    tx, ty = -ny, nx
    vrx = (vxj - wj * rjy) - (vxi - wi * riy)
    vry = (vyj + wj * rjx) - (vyi + wi * rix)
    vt = vrx * tx + vry * ty
    m_red = mi * mj / (mi + mj)
    m_t = 1.0 / (1.0 / mi + 1.0 / mj + l1 * l1 / Ii + l2 * l2 / Ij)
    return l1, l2, vt, m_red, m_t


def base_kinematics(rx, ry, vx, w, m, I):
    """A body on the base (n = (0, 1), t = (-1, 0)): lever arm r = S - x_c (m), the body's vx
    (m/s) and spin (rad/s), mass (kg) and moment of inertia (kg m^2). Returns (l1 (m), v_t (m/s),
    m_t (kg)); m_red is the body's mass."""
    l1 = math.sqrt(rx * rx + ry * ry)
    vt = -(vx - w * ry)
    m_t = 1.0 / (1.0 / m + l1 * l1 / I)
    return l1, vt, m_t


def wall_kinematics(rx, ry, vx, vy, w, ux, uy, nx, ny, m, I):
    """A body on a wall of infinite mass and any orientation, fixed or moving (polycontact.walls):
    lever arm r = S - x_c (m), the body's velocity (m/s) and spin (rad/s), the wall's velocity at
    S (ux, uy) (m/s), the unit normal (nx, ny) from the wall into the body, mass (kg) and moment
    of inertia (kg m^2). The wall is body i, the body j of ``pair_kinematics`` (v_t: the body's
    velocity relative to the wall's at S, along t = n turned by +90 degrees). Returns (l1 (m),
    v_t (m/s), m_t (kg)); m_red is the body's mass."""
    l1 = math.sqrt(rx * rx + ry * ry)
    vt = ((vx - w * ry) - ux) * (-ny) + ((vy + w * rx) - uy) * nx
    m_t = 1.0 / (1.0 / m + l1 * l1 / I)
    return l1, vt, m_t


def force_on_j(fn, ft, nx, ny):
    """The contact force on body j (N), F_n n - F_t t with t = (-ny, nx). (The base's on a body,
    n = (0, 1), is (F_t, F_n): the engines write it so, without the products by 0 and 1.)"""
    return fn * nx + ft * ny, fn * ny - ft * nx


def torque(rx, ry, fx, fy):
    """The torque (N m) of the force (fx, fy) (N) applied at the lever arm (rx, ry) (m)."""
    return rx * fy - ry * fx
