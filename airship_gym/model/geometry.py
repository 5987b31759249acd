"""Hull, fin, control-surface and thruster geometry, and the quadrature stations along the hull.

Frames (the paper's, Sec. II.A): body frame at the centre of volume (c.v.) of the undeformed
hull, x along the centreline toward the nose, z down, y to starboard. Stations ``eps`` run from
the nose aft (Fig. 6), so ``x = eps_cv - eps``. Everything here is independent of the state and
is computed once.

Quadrature rule (used by every hull integral in the project): composite Gauss-Legendre with
``n_gauss`` points on each of ``n_elements`` elements. Element ends include every station where
an integrand has a kink or a jump (nose, tail, x_m, eps_V, fin root ends, mass-segment ends), so
each element integrand is smooth; elements are spread over the intervals in proportion to their
length. The same elements carry the finite-element beam of :mod:`structure`, so mode shapes are
exact cubics on every element. ``tests/model/test_geometry.py`` and ``scripts/convergence.py``
show the integrals converging with ``n_elements``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from airship_gym.params.schema import Airship, Fins, Hull

__all__ = [
    "Stations",
    "HullGeometry",
    "FinGeometry",
    "Geometry",
    "make_stations",
    "lamb_k_factors",
]


@dataclass(frozen=True)
class Stations:
    """Composite Gauss-Legendre stations along the hull.

    Attributes:
        nodes: element end stations, (n_elements + 1,) [m].
        eps: quadrature stations, (n_elements * n_gauss,) [m].
        w: quadrature weights, same shape [m].
        element: index of the element of each station, same shape.
    """

    nodes: np.ndarray
    eps: np.ndarray
    w: np.ndarray
    element: np.ndarray
    n_gauss: int

    def integrate(self, values: np.ndarray) -> np.ndarray:
        """Integral over the hull of values sampled at ``eps`` (last axis)."""
        return np.asarray(values) @ self.w


def make_stations(length: float, breakpoints, n_elements: int = 120,
                  n_gauss: int = 4) -> Stations:
    """Stations for the composite rule described in the module docstring."""
    if n_elements < 1 or n_gauss < 1:
        raise ValueError(f"n_elements and n_gauss must be >= 1, got {n_elements}, {n_gauss}")
    bp = np.unique(np.clip(np.concatenate([[0.0, length], np.asarray(breakpoints, float)]),
                           0.0, length))
    spans = np.diff(bp)
    spans_ok = spans > 1e-9 * length
    bp = np.concatenate([bp[:1], bp[1:][spans_ok]])
    spans = np.diff(bp)
    counts = np.maximum(1, np.round(n_elements * spans / length).astype(int))
    nodes = np.unique(np.concatenate(
        [np.linspace(a, b, c + 1) for a, b, c in zip(bp[:-1], bp[1:], counts, strict=True)]))
    g, gw = np.polynomial.legendre.leggauss(n_gauss)
    h = np.diff(nodes)
    eps = (nodes[:-1, None] + 0.5 * h[:, None] * (g[None, :] + 1.0)).ravel()
    w = (0.5 * h[:, None] * gw[None, :]).ravel()
    element = np.repeat(np.arange(len(h)), n_gauss)
    return Stations(nodes=nodes, eps=eps, w=w, element=element, n_gauss=n_gauss)


class HullGeometry:
    """Hull of revolution: R(eps), S(eps), dS/deps, volume, c.v. and the equivalent ellipsoid."""

    def __init__(self, hull: Hull):
        self.params = hull
        self.length = hull.length
        self.x_m = hull.max_radius_station * hull.length

    def radius(self, eps):
        """R(eps) [m]."""
        return self.params.radius(eps)

    def radius_slope(self, eps):
        """dR/deps [-]."""
        return self.params.radius_slope(eps)

    def area(self, eps):
        """S(eps) = pi R^2 [m^2]."""
        return np.pi * self.radius(eps) ** 2

    def area_slope(self, eps):
        """dS/deps [m] in closed form (finite at the nose and tail, unlike dR/deps, except for a
        'superelliptic' nose_exponent > 2 or tail_exponent < 1/2: see ``Hull.area_slope``)."""
        h = self.params
        if h.profile == "superelliptic":
            return h.area_slope(eps)
        e = np.asarray(eps, dtype=float)
        L, Rm, xm, q = h.length, h.max_radius, self.x_m, h.tail_exponent
        g = np.clip(1.0 - ((e - xm) / (L - xm)) ** 2, 0.0, None)
        fore = np.pi * Rm**2 * 2.0 * (xm - e) / xm**2
        with np.errstate(divide="ignore", invalid="ignore"):
            aft = np.pi * Rm**2 * 2.0 * q * np.where(g > 0, g ** (2 * q - 1), 0.0) * (
                -2.0 * (e - xm) / (L - xm) ** 2)
        out = np.where(e <= xm, fore, aft)
        return np.where((e < 0) | (e > L), 0.0, out)

    def breakpoints(self) -> list[float]:
        return [0.0, self.x_m, self.length]

    def volume(self, st: Stations) -> float:
        """V_B = int S deps [m^3]."""
        return float(st.integrate(self.area(st.eps)))

    def centre_of_volume(self, st: Stations) -> float:
        """Station of the c.v., int eps S / V [m]."""
        return float(st.integrate(st.eps * self.area(st.eps)) / self.volume(st))

    def surface_area(self, st: Stations) -> float:
        """Wetted area int 2 pi R sqrt(1 + R'^2) deps = int sqrt((2 pi R)^2 + (dS/deps)^2) [m^2]."""
        e = st.eps
        return float(st.integrate(np.sqrt((2 * np.pi * self.radius(e)) ** 2
                                          + self.area_slope(e) ** 2)))

    def equivalent_ellipsoid(self, st: Stations) -> tuple[float, float]:
        """(length, diameter) of the prolate spheroid with the same length and volume."""
        V = self.volume(st)
        return self.length, float(np.sqrt(6.0 * V / (np.pi * self.length)))

    def hopkins_viscous_start(self, st: Stations) -> float:
        """eps_V/L = 0.378 + 0.527 eps_1/L, eps_1 the station of most negative dS/deps.

        The rule Li & Nahon inherit from Jones & DeLaurier (sheet sec. 6, tag [R]). Used to check
        the file's ``hull.viscous_start``, not to override it.
        """
        e = np.linspace(0.0, self.length, 20001)
        e1 = e[np.argmin(self.area_slope(e))]
        return float(self.length * (0.378 + 0.527 * e1 / self.length))


def lamb_k_factors(fineness: float) -> tuple[float, float, float]:
    """Lamb's added-mass factors (k1, k2, k') of a prolate spheroid of fineness a/b.

    Closed form (Lamb, Hydrodynamics, sec. 373; sheet sec. 13)::

        e = sqrt(1 - 1/f^2),  alpha0 = 2(1-e^2)/e^3 (atanh(e) - e),
        beta0 = 1/e^2 - (1-e^2)/e^3 atanh(e)
        k1 = alpha0/(2-alpha0),  k2 = beta0/(2-beta0),
        k' = e^4 (beta0-alpha0) / ((2-e^2)(2e^2 - (2-e^2)(beta0-alpha0)))
    """
    if not fineness > 1.0:
        raise ValueError(f"fineness must be > 1 for a prolate spheroid, got {fineness}")
    e = np.sqrt(1.0 - 1.0 / fineness**2)
    at = np.arctanh(e)
    a0 = 2.0 * (1.0 - e**2) / e**3 * (at - e)
    b0 = 1.0 / e**2 - (1.0 - e**2) / e**3 * at
    k1 = a0 / (2.0 - a0)
    k2 = b0 / (2.0 - b0)
    kp = e**4 * (b0 - a0) / ((2.0 - e**2) * (2.0 * e**2 - (2.0 - e**2) * (b0 - a0)))
    return float(k1), float(k2), float(kp)


class FinGeometry:
    """Identical trapezoidal fins whose root follows the hull surface (Sec. III.C, Fig. 5).

    The planform is mapped from (xi, sigma) in [0, 1]^2, chord fraction and span fraction::

        P(xi, sigma) = (1 - sigma) P_root(xi) + sigma P_tip(xi)
        P_root(xi) = (eps_LEr + xi c_r, R(eps_LEr + xi c_r))     on the hull surface
        P_tip(xi)  = (eps_LEr + d_tip + xi c_t, b)                at the semispan

    in the (eps, s) plane of the fin, s the distance from the centreline. The chordwise lift
    distribution is the flat-plate one, Delta C_p_alpha(xi) = 4 sqrt((1 - xi)/xi) (sheet sec. 5,
    [E]), which integrates to 2 pi c; xi = (1 - cos theta)/2 removes its leading-edge singularity.

    Attributes (quadrature over one fin, ``n_chord * n_span`` points):
        eps_q, s_q: station and span coordinate of each point [m].
        w_area: area weight |J| dxi dsigma [m^2].
        w_lift: Delta C_p_alpha |J| dxi dsigma [m^2], the weight of Eqs. (25), (28) and (29).
    """

    def __init__(self, fins: Fins, hull: HullGeometry, n_chord: int = 16, n_span: int = 12):
        self.params = fins
        self.hull = hull
        self.angles = np.deg2rad(np.asarray(fins.angles_deg, dtype=float))  # (n_fins,)
        self.n_fins = len(self.angles)
        # span direction e_s and normal n_F = [0, cos phi, -sin phi] (Sec. III.C), (n_fins, 3)
        self.span_dir = np.stack([0 * self.angles, np.sin(self.angles), np.cos(self.angles)], 1)
        self.normal = np.stack([0 * self.angles, np.cos(self.angles), -np.sin(self.angles)], 1)
        f = fins
        self.root_le = f.root_le_station
        self.root_te = f.root_le_station + f.root_chord
        self.tip_le = f.root_le_station + f.tip_le_offset
        self.tip_te = self.tip_le + f.tip_chord
        self._quadrature(n_chord, n_span)

    def breakpoints(self) -> list[float]:
        return sorted({self.root_le, self.root_te, self.tip_le, self.tip_te})

    def _map(self, xi, sigma):
        f, h = self.params, self.hull
        er = self.root_le + xi * f.root_chord
        sr = h.radius(er)
        et = self.tip_le + xi * f.tip_chord
        eps = (1 - sigma) * er + sigma * et
        s = (1 - sigma) * sr + sigma * f.semispan
        # Jacobian d(eps, s)/d(xi, sigma)
        de_dxi = (1 - sigma) * f.root_chord + sigma * f.tip_chord
        ds_dxi = (1 - sigma) * h.radius_slope(er) * f.root_chord
        de_ds = et - er
        ds_ds = f.semispan - sr
        jac = np.abs(de_dxi * ds_ds - ds_dxi * de_ds)
        return eps, s, jac

    def _quadrature(self, n_chord: int, n_span: int) -> None:
        gt, wt = np.polynomial.legendre.leggauss(n_chord)
        theta = 0.5 * np.pi * (gt + 1.0)
        w_theta = 0.5 * np.pi * wt
        xi = 0.5 * (1.0 - np.cos(theta))
        dxi = 0.5 * np.sin(theta) * w_theta          # dxi = sin(theta)/2 dtheta
        dcp_dxi = 2.0 * (1.0 + np.cos(theta)) * w_theta  # Delta C_p_alpha dxi, smooth in theta
        gs, ws = np.polynomial.legendre.leggauss(n_span)
        sig = 0.5 * (gs + 1.0)
        dsig = 0.5 * ws
        XI, SIG = np.meshgrid(xi, sig, indexing="ij")
        eps, s, jac = self._map(XI, SIG)
        self.eps_q = eps.ravel()
        self.s_q = s.ravel()
        self.w_area = (jac * dxi[:, None] * dsig[None, :]).ravel()
        self.w_lift = (jac * dcp_dxi[:, None] * dsig[None, :]).ravel()
        self.xi_q = XI.ravel()
        self._dxi, self._dsig = dxi, dsig

    @property
    def area(self) -> float:
        """Exposed planform area of one fin [m^2]."""
        return float(self.w_area.sum())

    def hull_factor(self) -> np.ndarray:
        """(1 + R^2/s^2) of Eq. (25) at each quadrature point, (n_q,)."""
        return 1.0 + self.hull.radius(self.eps_q) ** 2 / self.s_q**2

    def quarter_chord_centre(self) -> tuple[float, float]:
        """(eps, s) of the centre of the quarter-chord line (Eq. 26, Eq. 31)."""
        f = self.params
        e_r = self.root_le + 0.25 * f.root_chord
        e_t = self.tip_le + 0.25 * f.tip_chord
        return 0.5 * (e_r + e_t), 0.5 * (float(self.hull.radius(e_r)) + f.semispan)

    def flap_centroid(self) -> tuple[float, float, float]:
        """(eps, s, area) of the control surface: the aft ``flap_chord`` of every chord."""
        f = self.params
        xi1 = np.linspace(0.0, 1.0, 65)
        gs, ws = np.polynomial.legendre.leggauss(24)
        tot = me = ms = 0.0
        for sg, wsg in zip(0.5 * (gs + 1), 0.5 * ws, strict=True):
            chord = (1 - sg) * f.root_chord + sg * f.tip_chord
            xi = 1.0 - f.flap_chord / chord * (1.0 - xi1)
            eps, s, jac = self._map(xi, sg)
            dxi = np.gradient(xi)
            wq = jac * dxi * wsg
            tot += wq.sum()
            me += (eps * wq).sum()
            ms += (s * wq).sum()
        return me / tot, ms / tot, tot


class Geometry:
    """All state-independent geometry of one airship, in the body frame where it applies."""

    def __init__(self, ship: Airship, n_elements: int = 120, n_gauss: int = 4):
        self.ship = ship
        self.hull = HullGeometry(ship.hull)
        self.fins = FinGeometry(ship.fins, self.hull)
        seg = [v for c in ship.mass_components if c.kind == "segment" for v in (c.start, c.end)]
        bps = (self.hull.breakpoints() + [ship.hull.viscous_start] + self.fins.breakpoints()
               + [t.station for t in ship.thrusters] + seg)
        self.stations = make_stations(ship.hull.length, bps, n_elements, n_gauss)
        st = self.stations
        self.volume = self.hull.volume(st)
        self.eps_cv = self.hull.centre_of_volume(st)
        self.surface_area = self.hull.surface_area(st)
        self.eq_length, self.eq_diameter = self.hull.equivalent_ellipsoid(st)
        self.fineness = ship.hull.length / (2.0 * ship.hull.max_radius)
        self.eq_fineness = self.eq_length / self.eq_diameter

    def x_of(self, eps):
        """Body x [m] of stations eps [m] (x = eps_cv - eps)."""
        return self.eps_cv - np.asarray(eps, dtype=float)

    def thruster_positions(self) -> np.ndarray:
        """r_T of every thruster in the body frame, (n_thrusters, 3) [m] (Eq. 9)."""
        return np.array([[self.eps_cv - t.station, t.y, t.z] for t in self.ship.thrusters],
                        dtype=float).reshape(-1, 3)

    def _fin_point(self, eps: float, s: float) -> np.ndarray:
        """Body-frame points (n_fins, 3) at (eps, s) on every fin."""
        return np.array([self.eps_cv - eps, 0.0, 0.0]) + s * self.fins.span_dir

    def fin_quarter_chord_positions(self) -> np.ndarray:
        """r(c/4) of every fin, (n_fins, 3) [m] (Eqs. 26, 31)."""
        return self._fin_point(*self.fins.quarter_chord_centre())

    def control_surface_positions(self) -> np.ndarray:
        """r_delta of every control surface: the flap-area centroid, (n_fins, 3) [m] (Eq. 32).

        Li & Nahon's method for r_delta [7] was not reachable; the centroid of the flap area is
        this project's choice (stated in the README).
        """
        e, s, _ = self.fins.flap_centroid()
        return self._fin_point(e, s)

    def control_mixing(self) -> np.ndarray:
        """Per-fin flap deflection from (delta_E, delta_R), (n_fins, 2).

        A flap deflection delta_k > 0 turns fin k's normal force along +n_F. The elevator
        (positive trailing edge down) must push the tail up (-z): delta_k = delta_E sin(phi_k);
        the rudder (positive trailing edge left) pushes the tail to starboard (+y):
        delta_k = delta_R cos(phi_k). For an X tail every flap moves for both.
        """
        return np.stack([np.sin(self.fins.angles), np.cos(self.fins.angles)], axis=1)
