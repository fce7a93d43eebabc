"""The coarse-grained stress and density fields inside a heap (issue 34; docs/measurements.md,
"Inside the heap").

Coarse graining (Goldhirsch, Granular Matter 12, 2010; Weinhart, Thornton, Luding and Bokhove,
Granular Matter 14, 2012). With a smooth kernel phi of unit integral, the density and the contact
stress at a point r of the plane are

    rho(r)       = sum_i m_i phi(r - r_i)                                       [kg/m^2]
    sigma_ab(r)  = - sum_i sum_(c of i) f_ic,a b_ic,b  int_0^1 phi(r - r_i - t b_ic) dt   [N/m]

summed over every particle i and every contact c of it (the particle contacts of contacts.csv
on both of their particles, and the base contacts), with f_ic the force on i at its force point
and b_ic the branch vector from i's centre of mass to that point. The minus sign makes
compression positive, as in soil mechanics: sigma_yy under a heap is the weight above a point,
and sigma_yy on the base is the base pressure p(x) of pressure.py. In two dimensions a stress is
a force per length, N/m, like the base pressure. The first index is the force's, the second the
branch's; the field is symmetric where the particles' torques balance.

Because d/dt phi(r - r_i - t b) = -b . grad phi, the divergence over the second index is
exactly sum_i F_i phi(r - r_i) minus the base forces spread over the base: in a heap at rest,
away from the base by more than the kernel's reach, -div sigma + rho g = 0 (the momentum
balance, ``momentum_residual``). Where a run has velocities (particles.csv columns vx, vy; no
engine writes them yet), the kinetic stress sum_i m_i v'_a v'_b phi(r - r_i) with v' = v - u(r)
is added; a heap at rest has none worth the name.

The kernel is Lucy's polynomial, phi(r) = 5 / (pi c^2) (1 + 3 q) (1 - q)^3 for q = r / c < 1,
zero beyond its cutoff c: smooth, of compact support (each contact touches only the grid nodes
within c of its branch, so the cost is linear in the contacts), its standard deviation along one
axis c / sqrt(20) ~ 0.22 c. The branch integral is a 4-point Gauss-Legendre rule (a branch is a
particle radius, a tenth of a cutoff of three diameters).

Near the base the kernel reaches below y = 0, where there is no material. ``boundary =
"corrected"`` (the default) uses there the half-plane's local-linear boundary kernel (Jones,
Statistics and Computing 3, 1993): at a node of height y < c the kernel phi is replaced by
phi (A + B (y' - y)), with A and B such that it integrates to one over y' >= 0 and has no first
moment there, so that a field that varies linearly with height is read without bias up to the
base itself. sigma_yy on the base line then reads the base pressure smoothed over about c (the
bias left is of the curvature's order). With ``boundary = "none"`` the fields fall to half on
the base, as the raw sums do.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from heapcore.contract import Run
from heapcore.errors import AnalysisError

GAUSS_T, GAUSS_W = (0.5 * (np.polynomial.legendre.leggauss(4)[0] + 1.0),
                    0.5 * np.polynomial.legendre.leggauss(4)[1])  # 4-point rule on [0, 1]
CUTOFF_DIAMETERS = 3.0  # the default cutoff c, in mean equivalent diameters 2 sqrt(area / pi)
NODES_PER_CUTOFF = 3.0  # the default grid spacing is c / 3
BOUNDARIES = ("corrected", "none")


@njit(cache=True)
def lucy(r2: float, c: float) -> float:
    """Lucy's 2D kernel at squared distance r2 (m^2) for cutoff c (m), 1/m^2; unit integral."""
    if r2 >= c * c:
        return 0.0
    q = math.sqrt(r2) / c
    return 5.0 / (math.pi * c * c) * (1.0 + 3.0 * q) * (1.0 - q) ** 3


@njit(cache=True)
def deposit_branches(x0, y0, h, c, sx, sy, ex, ey, fx, fy, gauss_t, gauss_w, sigma, sigma1):
    """sigma (ny, nx, 4) += -f_a b_b int_0^1 phi(node - s - t b) dt for every branch, and
    sigma1 the same with phi times the height of the point above the node, (y' - y).

    Grid node (j, i) sits at (x0 + i h, y0 + j h), m; c the kernel's cutoff, m. Branch k runs from
    (sx, sy)[k] (a centre of mass, m) to (ex, ey)[k] (its force point, m) and carries the force
    (fx, fy)[k] (N) on the particle. The 4 components are xx, xy, yx, yy (N/m; sigma1 N).
    """
    ny, nx = sigma.shape[0], sigma.shape[1]
    for k in range(sx.shape[0]):
        bx, by = ex[k] - sx[k], ey[k] - sy[k]
        sxx, sxy, syx, syy = -fx[k] * bx, -fx[k] * by, -fy[k] * bx, -fy[k] * by
        for g in range(gauss_t.shape[0]):
            px, py = sx[k] + gauss_t[g] * bx, sy[k] + gauss_t[g] * by
            i0 = max(0, int(math.ceil((px - c - x0) / h)))
            i1 = min(nx - 1, int(math.floor((px + c - x0) / h)))
            j0 = max(0, int(math.ceil((py - c - y0) / h)))
            j1 = min(ny - 1, int(math.floor((py + c - y0) / h)))
            for j in range(j0, j1 + 1):
                dy = y0 + j * h - py
                for i in range(i0, i1 + 1):
                    dx = x0 + i * h - px
                    w = gauss_w[g] * lucy(dx * dx + dy * dy, c)
                    if w != 0.0:
                        sigma[j, i, 0] += sxx * w
                        sigma[j, i, 1] += sxy * w
                        sigma[j, i, 2] += syx * w
                        sigma[j, i, 3] += syy * w
                        sigma1[j, i, 0] -= sxx * w * dy
                        sigma1[j, i, 1] -= sxy * w * dy
                        sigma1[j, i, 2] -= syx * w * dy
                        sigma1[j, i, 3] -= syy * w * dy


@njit(cache=True)
def deposit_points(x0, y0, h, c, px, py, values, field, field1):
    """field (ny, nx, k) += values[n] phi(node - p_n) for every point p_n = (px, py)[n] (m),
    field1 the same with phi times (y_n - y); values (N, k) in any unit, the fields in that unit
    per m^2 (field1 per m)."""
    ny, nx, nk = field.shape
    for n in range(px.shape[0]):
        i0 = max(0, int(math.ceil((px[n] - c - x0) / h)))
        i1 = min(nx - 1, int(math.floor((px[n] + c - x0) / h)))
        j0 = max(0, int(math.ceil((py[n] - c - y0) / h)))
        j1 = min(ny - 1, int(math.floor((py[n] + c - y0) / h)))
        for j in range(j0, j1 + 1):
            dy = y0 + j * h - py[n]
            for i in range(i0, i1 + 1):
                dx = x0 + i * h - px[n]
                w = lucy(dx * dx + dy * dy, c)
                if w != 0.0:
                    for k in range(nk):
                        field[j, i, k] += values[n, k] * w
                        field1[j, i, k] -= values[n, k] * w * dy


def kernel_moments_above_base(y: np.ndarray, c: float, samples: int = 400):
    """(m0, m1, m2) (each like y): the moments int phi(r' - r) (y' - y)^k dA' over y' >= 0 of
    Lucy's kernel centred at height y (m): m0 the share above the base (1 for y >= c, 1/2 at
    y = 0), m1 (m) and m2 (m^2) its first and second moments there, from the kernel's marginal
    in y integrated numerically."""
    dt = c / samples
    t = (np.arange(-samples, samples) + 0.5) * dt  # offsets y' - y, m
    marginal = lucy_marginal(t, c, samples)  # phi_y(t), 1/m
    inside = np.asarray(y, dtype=float)[..., None] + t >= 0.0
    return tuple(np.sum(np.where(inside, marginal * t ** k, 0.0), axis=-1) * dt for k in range(3))


def lucy_marginal(t: np.ndarray, c: float, samples: int = 400) -> np.ndarray:
    """Lucy's kernel integrated over one axis, at offsets t (m) along the other: 1/m."""
    u = (np.arange(samples) + 0.5) * (c / samples)
    q = np.sqrt(np.asarray(t, dtype=float)[..., None] ** 2 + u ** 2) / c
    phi = np.where(q < 1.0, 5.0 / (np.pi * c * c) * (1.0 + 3.0 * q) * (1.0 - q) ** 3, 0.0)
    return 2.0 * phi.sum(axis=-1) * (c / samples)


def boundary_corrected(f0: np.ndarray, f1: np.ndarray, y: np.ndarray, c: float) -> np.ndarray:
    """The local-linear boundary estimate (m2 f0 - m1 f1) / (m0 m2 - m1^2) of a field from its
    raw kernel sums f0 (ny, nx, ...) and their first moments f1 (the same times (y' - y)), on
    rows at heights y (ny,), m; rows at y >= c keep f0."""
    m0, m1, m2 = kernel_moments_above_base(y, c)
    det = m0 * m2 - m1 * m1
    near = y < c
    shape = (-1,) + (1,) * (f0.ndim - 1)
    a = np.where(near, m2 / np.where(near, det, 1.0), 1.0).reshape(shape)
    b = np.where(near, -m1 / np.where(near, det, 1.0), 0.0).reshape(shape)
    return a * f0 + b * f1


def branches(run: Run):
    """Every branch of the run: (start (M, 2) m, end (M, 2) m, force on the particle (M, 2) N).

    A particle contact (contacts.csv, force on j = fn n - ft t, t = n turned by +90 degrees)
    gives two branches, one from each centre of mass to the force point; a base contact one,
    from the centre to its point (x, 0), with the base's force (ft, fn). A base element's force
    (particle id -1, a rough base) has no particle and is left out."""
    p = run.particles
    row = {int(i): k for k, i in enumerate(p["id"])}
    centre = np.column_stack([p["x"], p["y"]])
    starts, ends, forces = [], [], []
    c = run.contacts
    if c is not None and len(c["i"]):
        n = np.column_stack([c["nx"], c["ny"]])
        t = np.column_stack([-c["ny"], c["nx"]])
        f_on_j = c["fn"][:, None] * n - c["ft"][:, None] * t
        point = np.column_stack([c["x"], c["y"]])
        for side, sign in (("i", -1.0), ("j", 1.0)):
            rows = _rows(row, c[side], run, "contacts.csv")
            starts.append(centre[rows]), ends.append(point), forces.append(sign * f_on_j)
    b = run.base_contacts
    on = np.array([int(i) in row for i in b["particle_id"]], dtype=bool)
    if on.any():
        rows = _rows(row, b["particle_id"][on], run, "base_contacts.csv")
        starts.append(centre[rows])
        ends.append(np.column_stack([b["x"][on], np.zeros(int(on.sum()))]))
        forces.append(np.column_stack([b["ft"][on], b["fn"][on]]))
    if not starts:
        return np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2))
    return np.concatenate(starts), np.concatenate(ends), np.concatenate(forces)


def _rows(row: dict, ids, run: Run, name: str) -> np.ndarray:
    try:
        return np.array([row[int(i)] for i in ids], dtype=np.int64)
    except KeyError as e:
        raise AnalysisError(f"{run.path / name}: names particle {e.args[0]}, which particles.csv "
                            f"does not have") from None


class CoarseGrainedStress:
    """The stress, density and (with velocities) kinetic stress of a run on a square grid.

    Parameters: ``cutoff`` c of Lucy's kernel, m (default 3 mean equivalent diameters);
    ``spacing`` of the grid, m (default c / 3); ``boundary``: "corrected" (default) or "none"
    (module docstring); ``margin``: how far the grid reaches beyond the particles, m (default c).

    After ``compute(run)``: ``x`` (nx,), ``y`` (ny,) the nodes, m (y[0] = 0, the base);
    ``density`` (ny, nx) kg/m^2; ``sigma`` (ny, nx, 2, 2) N/m, compression positive, the contact
    part plus the kinetic part where the run has velocities (``kinetic``); ``cutoff``, ``spacing``, ``weight`` (N). Derived, on
    the symmetric part: ``pressure`` (sigma_1 + sigma_2) / 2 and ``shear`` (sigma_1 - sigma_2) / 2
    (N/m), ``stress_ratio`` shear / pressure (the mobilised friction sin phi), ``major_tilt``
    (rad, the major principal direction's angle from the vertical, positive when its lower end
    leans towards +x), ``asymmetry`` |sigma_xy - sigma_yx| / 2 (N/m).
    """

    def __init__(self, cutoff: float | None = None, spacing: float | None = None,
                 boundary: str = "corrected", margin: float | None = None):
        for name, v in (("cutoff", cutoff), ("spacing", spacing), ("margin", margin)):
            if v is not None and not (np.isfinite(v) and v > 0):
                raise AnalysisError(f"{name} must be a positive length in m, got {v}")
        if boundary not in BOUNDARIES:
            raise AnalysisError(f"boundary must be one of {', '.join(BOUNDARIES)}, got {boundary!r}")
        self._cutoff, self._spacing, self._margin, self.boundary = cutoff, spacing, margin, boundary

    def compute(self, run: Run) -> "CoarseGrainedStress":
        p = run.particles
        if len(p["id"]) == 0:
            raise AnalysisError(f"{run.path}: no particles to coarse-grain")
        c = self._cutoff or CUTOFF_DIAMETERS * float(np.mean(2.0 * np.sqrt(p["area"] / np.pi)))
        h = self._spacing or c / NODES_PER_CUTOFF
        margin = self._margin or c
        if c / h > 50:
            raise AnalysisError(f"spacing {h:g} m is too fine for cutoff {c:g} m (more than 50 nodes a cutoff)")
        reach = float(np.max(np.sqrt(p["area"] / np.pi))) * 2.0  # a particle's extent, generously
        x_lo, x_hi = float(p["x"].min()) - reach - margin, float(p["x"].max()) + reach + margin
        y_hi = float(p["y"].max()) + reach + margin
        nx, ny = int(math.ceil((x_hi - x_lo) / h)) + 1, int(math.ceil(y_hi / h)) + 1
        if nx * ny > 4_000_000:
            raise AnalysisError(f"a grid of {nx} x {ny} nodes is too large (spacing {h:g} m); give a coarser one")
        self.cutoff, self.spacing = c, h
        self.x, self.y = x_lo + h * np.arange(nx), h * np.arange(ny)
        start, end, force = branches(run)
        sigma, sigma1 = np.zeros((ny, nx, 4)), np.zeros((ny, nx, 4))
        deposit_branches(x_lo, 0.0, h, c, *_columns(start), *_columns(end), *_columns(force),
                         GAUSS_T, GAUSS_W, sigma, sigma1)
        mass = np.asarray(p["mass"], dtype=float)
        self.kinetic = "vx" in p and "vy" in p
        vx = np.asarray(p["vx"], dtype=float) if self.kinetic else np.zeros_like(mass)
        vy = np.asarray(p["vy"], dtype=float) if self.kinetic else np.zeros_like(mass)
        moments = np.column_stack([mass, mass * vx, mass * vy, mass * vx * vx, mass * vx * vy, mass * vy * vy])
        dens, dens1 = np.zeros((ny, nx, 6)), np.zeros((ny, nx, 6))
        deposit_points(x_lo, 0.0, h, c, np.asarray(p["x"], float), np.asarray(p["y"], float), moments,
                       dens, dens1)
        if self.boundary == "corrected":
            sigma = boundary_corrected(sigma, sigma1, self.y, c)
            dens = boundary_corrected(dens, dens1, self.y, c)
        rho = dens[..., 0]
        if self.kinetic:
            safe = np.where(rho > 0, rho, 1.0)
            ux, uy = dens[..., 1] / safe, dens[..., 2] / safe
            sigma[..., 0] += dens[..., 3] - rho * ux * ux
            sigma[..., 1] += dens[..., 4] - rho * ux * uy
            sigma[..., 2] += dens[..., 4] - rho * ux * uy
            sigma[..., 3] += dens[..., 5] - rho * uy * uy
        self.density = rho
        self.sigma = sigma.reshape(ny, nx, 2, 2)
        self.weight = float(mass.sum() * run.g)
        self._g = (float(run.meta.get("g_x", 0.0)), -run.g)
        return self

    # --- the principal stresses of the symmetric part ---------------------------------------
    @property
    def _sym(self):
        s = self.sigma
        return s[..., 0, 0], 0.5 * (s[..., 0, 1] + s[..., 1, 0]), s[..., 1, 1]

    @property
    def pressure(self) -> np.ndarray:
        sxx, _, syy = self._sym
        return 0.5 * (sxx + syy)

    @property
    def shear(self) -> np.ndarray:
        sxx, sxy, syy = self._sym
        return np.hypot(0.5 * (sxx - syy), sxy)

    @property
    def stress_ratio(self) -> np.ndarray:
        p = self.pressure
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(p > 0, self.shear / p, np.nan)

    @property
    def major_tilt(self) -> np.ndarray:
        """The major principal direction's angle from the vertical (rad, ``major_tilt``)."""
        return major_tilt(self.sigma)

    @property
    def asymmetry(self) -> np.ndarray:
        return 0.5 * np.abs(self.sigma[..., 0, 1] - self.sigma[..., 1, 0])

    # --- checks ------------------------------------------------------------------------------
    def momentum_residual(self) -> np.ndarray:
        """-div sigma + rho g (ny, nx, 2), N/m^2, by central differences of the grid (NaN on
        its border): zero in a heap at rest, away from the base by more than the kernel's reach
        plus a branch."""
        s, h = self.sigma, self.spacing
        div = np.full(s.shape[:2] + (2,), np.nan)
        for a in range(2):
            div[1:-1, 1:-1, a] = ((s[1:-1, 2:, a, 0] - s[1:-1, :-2, a, 0]) / (2 * h)
                                  + (s[2:, 1:-1, a, 1] - s[:-2, 1:-1, a, 1]) / (2 * h))
        g = np.array(self._g)
        return -div + self.density[..., None] * g

    def base_line(self) -> tuple[np.ndarray, np.ndarray]:
        """(x (nx,) m, sigma_yy on the base, y = 0 (nx,) N/m)."""
        return self.x, self.sigma[0, :, 1, 1]

    def smoothed_base_pressure(self, run: Run) -> np.ndarray:
        """The base's own normal forces spread along the base by the kernel's marginal in x,
        at the nodes ``x`` (nx,), N/m: what ``base_line`` reads when the field is linear in
        height over the kernel's reach."""
        c = self.cutoff
        t = np.linspace(-c, c, 801)
        marginal = lucy_marginal(t, c)
        b = run.base_contacts
        return np.array([np.sum(b["fn"] * np.interp(x - b["x"], t, marginal, left=0.0, right=0.0))
                         for x in self.x])

    def row(self, height: float) -> int:
        """The grid row nearest to a height (m)."""
        return int(np.clip(round(height / self.spacing), 0, len(self.y) - 1))


def major_tilt(tensor: np.ndarray) -> np.ndarray:
    """The major principal direction of (..., 2, 2) tensors (their symmetric part) as its angle
    from the vertical, rad in [-pi/2, pi/2), positive when its lower end leans towards +x (its
    upper end towards -x). Stresses and fabric tensors alike."""
    txx, tyy = tensor[..., 0, 0], tensor[..., 1, 1]
    txy = 0.5 * (tensor[..., 0, 1] + tensor[..., 1, 0])
    theta = 0.5 * np.arctan2(2.0 * txy, txx - tyy)  # the major direction from the +x axis
    # the line (cos theta, sin theta); its angle from the downward vertical towards +x, wrapped
    return (theta + np.pi) % np.pi - 0.5 * np.pi


def _columns(a: np.ndarray):
    a = np.ascontiguousarray(a, dtype=float)
    return a[:, 0].copy(), a[:, 1].copy()
