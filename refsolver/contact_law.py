"""The contact law of the paper's model for one contact (MODEL.md "Contact between two polygons";
paper A.3-A.5), as a plain Python function of scalars.

Normal: F_el = Y A / l with 1/l = 1/l1 + 1/l2; damping F_d = gamma_n sqrt(m_red Y) (dA/dt) / l
with dA/dt = (A - A_prev) / dt from the last accepted step, cut so that F_d >= -F_el (a contact
never pulls). Tangential, at the force point S: F_t,el = F_t,el,prev + Y_t v_t dt with
Y_t = 2/7 Y, the damping sqrt(m_t Y_t) v_t, their sum truncated at mu F_n (then the elastic part
is put on the Coulomb limit).

math only: ``refsolver.forces`` compiles it with numba, YADE's scripts call it as it is.
"""
import math


def contact_law(A, A_prev, ft_prev, l1, l2, m_red, m_t, vt, Y, Yt, gamma_n, mu, dt):
    """Normal and tangential force magnitudes of one contact.

    A, A_prev: overlap area now and at the last accepted step (m^2); ft_prev: the elastic
    tangential force of the last accepted step (N); l1, l2: distances of S from the centres of
    mass (m; l2 = inf for a wall); m_red, m_t: reduced and tangential mass (kg); vt: relative
    tangential velocity at S (m/s); Y, Yt: normal and tangential stiffness (N/m); dt: s.
    Returns (F_n, F_t, new elastic F_t), in N.
    """
    inv_l = 1.0 / l1 + (0.0 if math.isinf(l2) else 1.0 / l2)
    f_el = Y * A * inv_l
    f_d = gamma_n * math.sqrt(m_red * Y) * (A - A_prev) / dt * inv_l
    if f_d < -f_el:
        f_d = -f_el
    fn = f_el + f_d
    ft_el = ft_prev + Yt * vt * dt
    ft = ft_el + math.sqrt(m_t * Yt) * vt
    limit = mu * fn
    if abs(ft) > limit:
        ft = limit if ft > 0.0 else -limit
        ft_el = ft
    return fn, ft, ft_el
