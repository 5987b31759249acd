"""Frozen, typed dataclasses for one airship's physical parameters.

The TOML file is the only source of numbers: nothing here has a physical default. Each field
carries its unit and its admissible range in ``metadata``; :mod:`airship_gym.params.io` reads
those to validate a file and to name the offending key in its error messages.

Longitudinal positions are stations ``eps`` measured from the nose along the undeformed
centreline, as in the paper (Fig. 6). Lateral and vertical offsets are body-frame ``y`` (to
starboard) and ``z`` (down) from the centreline. The body frame origin, the centre of volume, is
computed from the hull profile, so no position in the file depends on it.

Bounds: every number must be finite; the ``gt``/``ge``/``lt``/``le`` limits below reject what is
non-physical (a negative mass) and absurd magnitudes (``envelope_ET = 1e308``) that would pass the
loader only to overflow in the physics later. Upper limits are set far above any airship built,
so they never constrain a real design; each carries its reasoning in a ``[bound]`` comment. The
cross-field checks (fineness >= 1, fins and masses on the hull, ...) are in
:func:`airship_gym.params.io._check_physics`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# [bound] The longest hull the schema admits. The largest airships built were ~245 m long
# (Hindenburg, Graf Zeppelin II); every station, chord, span and offset is bounded by this too.
MAX_LENGTH = 1000.0


def _f(unit: str, *, gt: float | None = None, ge: float | None = None,
       lt: float | None = None, le: float | None = None, doc: str = ""):
    """A float field with its unit and bounds (read by the loader)."""
    return field(metadata={"unit": unit, "gt": gt, "ge": ge, "lt": lt, "le": le, "doc": doc})


@dataclass(frozen=True)
class Meta:
    name: str = field(metadata={"doc": "human-readable airship name"})
    description: str = field(metadata={"doc": "one line on what the file models"})


@dataclass(frozen=True)
class Environment:
    # [bound] ISA sea level is 1.225 kg/m^3; 2 kg/m^3 is sea-level air at -97 C, colder than
    # any air recorded on Earth
    air_density: float = _f("kg/m^3", gt=0.0, le=2.0)
    # [bound] Earth 9.81, Jupiter's cloud tops 24.8 m/s^2
    gravity: float = _f("m/s^2", gt=0.0, le=30.0)


@dataclass(frozen=True)
class Hull:
    """Hull of revolution.

    ``profile`` selects the radius law R(eps), x_m = ``max_radius_station`` L:

    * ``"elliptic_power"``: elliptic forebody and power-law afterbody (parameter sheet Sec. 3)::

          R = R_m sqrt(1 - ((x_m - eps)/x_m)^2)              0 <= eps <= x_m
          R = R_m (1 - ((eps - x_m)/(L - x_m))^2)^tail_exponent   x_m < eps <= L

    * ``"ellipsoid"``: R = R_m sqrt(1 - (2 eps/L - 1)^2) (``max_radius_station`` must be 0.5 and
      ``tail_exponent`` 0.5, which makes the general law above reduce to it).

    * ``"superelliptic"``: a Lame-curve (superellipse) forebody and a two-exponent afterbody,
      t = (x_m - eps)/x_m and s = (eps - x_m)/(L - x_m) the normalised distances from x_m::

          R = R_m (1 - t^n)^(1/n)                             0 <= eps <= x_m,  n = nose_exponent
          R = R_m (1 - s^p)^q                                 x_m < eps <= L,
                                                  p = tail_power, q = tail_exponent

      n = 2 is the elliptic nose, p = 2 the sheet's afterbody, so n = p = 2 is ``elliptic_power``
      (computed by this law's own formulas, not bit-for-bit). n > 1 and p > 1 make the slope
      continuous (zero) at x_m: the profile is smooth except for the blunt nose and, for q < 1,
      the tail point. [E] A few-parameter family to calibrate R(eps) within the published
      envelope (L, D, V); ``nose_exponent`` and ``tail_power`` are allowed for this profile only.
    """

    profile: str = field(metadata={"choices": ("elliptic_power", "ellipsoid", "superelliptic")})
    length: float = _f("m", gt=0.0, le=MAX_LENGTH)          # [bound] MAX_LENGTH
    # [bound] half of MAX_LENGTH (the fineness check also needs max_radius <= length / 2)
    max_radius: float = _f("m", gt=0.0, le=MAX_LENGTH / 2)
    max_radius_station: float = _f("-", gt=0.0, lt=1.0, doc="x_m / L")
    # [bound] 0.5 is an elliptic, 1 a parabolic afterbody; above 2 the tail is a thin cusp
    tail_exponent: float = _f("-", gt=0.0, le=2.0)
    viscous_start: float = _f("m", gt=0.0, le=MAX_LENGTH,    # [bound] a station (< length)
                              doc="eps_V, start of the viscous crossflow region")
    # [bound] n, p > 1: at n, p <= 1 the profile has a kink (a cone or a concave flank) at x_m;
    # above 10 the section is a cylinder with a flat end cap (10^-1/10 is 0.79: R reaches 0.97 R_m
    # at a quarter of the way to the end)
    nose_exponent: float | None = field(default=None, metadata={
        "unit": "-", "gt": 1.0, "ge": None, "lt": None, "le": 10.0, "optional": True,
        "doc": "n of the 'superelliptic' forebody"})
    tail_power: float | None = field(default=None, metadata={
        "unit": "-", "gt": 1.0, "ge": None, "lt": None, "le": 10.0, "optional": True,
        "doc": "p of the 'superelliptic' afterbody"})

    def radius(self, eps):
        """R(eps) [m] at stations ``eps`` [m] from the nose (0 outside the hull)."""
        if self.profile == "superelliptic":
            return self._super_radius(eps)
        e = np.asarray(eps, dtype=float)
        L, Rm = self.length, self.max_radius
        xm = self.max_radius_station * L
        fore = 1.0 - ((xm - e) / xm) ** 2
        aft = 1.0 - ((e - xm) / (L - xm)) ** 2
        with np.errstate(invalid="ignore"):
            r = np.where(e <= xm, Rm * np.sqrt(np.clip(fore, 0.0, None)),
                         Rm * np.clip(aft, 0.0, None) ** self.tail_exponent)
        return np.where((e < 0.0) | (e > L), 0.0, r)

    def radius_slope(self, eps):
        """dR/deps [-] (infinite at the nose of an elliptic forebody; callers avoid eps = 0)."""
        if self.profile == "superelliptic":
            return self._super_slope(eps, area=False)
        e = np.asarray(eps, dtype=float)
        L, Rm = self.length, self.max_radius
        xm = self.max_radius_station * L
        r = self.radius(e)
        with np.errstate(divide="ignore", invalid="ignore"):
            fore = Rm**2 * (xm - e) / xm**2 / r
            g = 1.0 - ((e - xm) / (L - xm)) ** 2
            aft = (-Rm * self.tail_exponent * np.clip(g, 1e-300, None) ** (self.tail_exponent - 1)
                   * 2.0 * (e - xm) / (L - xm) ** 2)
        return np.where(e <= xm, fore, aft)

    def area_slope(self, eps):
        """dS/deps = 2 pi R R' [m] of the ``"superelliptic"`` law (0 outside the hull). The other
        laws' closed form is :meth:`airship_gym.model.geometry.HullGeometry.area_slope`.

        Finite at the nose for n <= 2 and at the tail for q >= 1/2; otherwise it is infinite at
        that end (an integrable singularity of the surface-area integrand).
        """
        if self.profile != "superelliptic":
            raise ValueError("area_slope is the 'superelliptic' law's; profile is "
                             f"{self.profile!r}")
        return self._super_slope(eps, area=True)

    # ---- the "superelliptic" law: t = (x_m - eps)/x_m fore, s = (eps - x_m)/(L - x_m) aft ----

    def _ts(self, e):
        L = self.length
        xm = self.max_radius_station * L
        t = np.clip((xm - e) / xm, 0.0, 1.0)
        s = np.clip((e - xm) / (L - xm), 0.0, 1.0)
        return xm, L - xm, t, s

    def _super_radius(self, eps):
        e = np.asarray(eps, dtype=float)
        n, p, q = self.nose_exponent, self.tail_power, self.tail_exponent
        _, _, t, s = self._ts(e)
        fore = np.clip(1.0 - t**n, 0.0, None) ** (1.0 / n)
        aft = np.clip(1.0 - s**p, 0.0, None) ** q
        r = self.max_radius * np.where(e <= self.max_radius_station * self.length, fore, aft)
        return np.where((e < 0.0) | (e > self.length), 0.0, r)

    def _super_slope(self, eps, area: bool):
        """dR/deps, or dS/deps with ``area``::

            fore: dR/deps = R_m t^(n-1) (1 - t^n)^(1/n - 1) / x_m
                  dS/deps = 2 pi R_m^2 t^(n-1) (1 - t^n)^(2/n - 1) / x_m
            aft:  dR/deps = -R_m q p s^(p-1) (1 - s^p)^(q-1) / (L - x_m)
                  dS/deps = -2 pi R_m^2 q p s^(p-1) (1 - s^p)^(2q-1) / (L - x_m)
        """
        e = np.asarray(eps, dtype=float)
        n, p, q, Rm = self.nose_exponent, self.tail_power, self.tail_exponent, self.max_radius
        lf, la, t, s = self._ts(e)
        gf = np.clip(1.0 - t**n, 0.0, None)
        ga = np.clip(1.0 - s**p, 0.0, None)
        k = 2.0 if area else 1.0                       # power of R: S = pi R^2 vs R
        c = 2.0 * np.pi * Rm**2 if area else Rm
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            fore = c * t ** (n - 1.0) * gf ** (k / n - 1.0) / lf
            aft = -c * q * p * s ** (p - 1.0) * ga ** (k * q - 1.0) / la
        out = np.where(e <= lf, fore, aft)
        if area:                                       # S is 0 outside; R' is left as computed
            out = np.where((e < 0.0) | (e > self.length), 0.0, out)
        return out


@dataclass(frozen=True)
class Structure:
    # [bound] fabric envelopes are 1e5-1e6 N/m (Skyship-500: 4.3e5); a 1 cm steel shell is
    # 200 GPa x 0.01 m = 2e9 N/m. 1e10 admits a near-rigid hull for stiffness studies (the
    # simulator then asks for a smaller dt); 1e308 overflows to inf in the first product
    envelope_ET: float = _f("N/m", gt=0.0, le=1e10, doc="envelope modulus x thickness")
    # [bound] blimps run at 250-750 Pa; a full atmosphere (1e5 Pa) of overpressure bursts any
    # envelope
    internal_pressure: float = _f("Pa", gt=0.0, le=1e5,
                                  doc="envelope overpressure (wrinkling moment)")


@dataclass(frozen=True)
class Aerodynamics:
    crossflow_drag_coefficient: float = _f("-", ge=0.0, le=3.0, doc="C_DC, Eq. (21)")
    crossflow_efficiency: float = _f("-", ge=0.0, le=1.0, doc="eta, Eq. (21)")
    hull_axial_drag_coefficient: float = _f("-", ge=0.0, le=1.0, doc="C_DH0 on V^(2/3)")
    fin_axial_drag_coefficient: float = _f("-", ge=0.0, le=1.0, doc="C_DF0 on fin area")
    fin_lift_slope_3d: float = _f("1/rad", gt=0.0, le=6.3, doc="C_L_alpha, Eq. (25)")
    fin_lift_slope_2d: float = _f("1/rad", gt=0.0, le=7.0, doc="C_l_alpha, Eq. (25)")
    flap_efficiency: float = _f("-", gt=0.0, le=1.0, doc="eta_d, empirical flap correction")
    flap_3d_factor: float = _f("-", gt=0.0, le=2.0, doc="k_3D, 3-D flap factor")


@dataclass(frozen=True)
class Fins:
    """Identical trapezoidal fins around the tail.

    The planform lies in the plane that contains the hull axis and the span direction
    ``e_s = [0, sin(phi), cos(phi)]``; the fin normal is ``[0, cos(phi), -sin(phi)]`` (Sec. III.C).
    ``phi = 0`` is the lower vertical fin, 90 deg the starboard horizontal fin.
    """

    angles_deg: tuple[float, ...] = field(metadata={"unit": "deg", "doc": "Phi_F of each fin"})
    # [bound] stations, chords, offsets and the span: MAX_LENGTH (the cross-field checks then
    # keep the fin on the hull)
    root_le_station: float = _f("m", ge=0.0, le=MAX_LENGTH)
    root_chord: float = _f("m", gt=0.0, le=MAX_LENGTH)
    tip_chord: float = _f("m", gt=0.0, le=MAX_LENGTH)
    tip_le_offset: float = _f("m", ge=-MAX_LENGTH, le=MAX_LENGTH,
                              doc="tip leading edge aft of the root leading edge")
    semispan: float = _f("m", gt=0.0, le=MAX_LENGTH, doc="b: centreline to fin tip")
    flap_chord: float = _f("m", gt=0.0, le=MAX_LENGTH,
                           doc="c_f: control-surface chord at the trailing edge")
    # [bound] beyond ~45 deg a flap is stalled and the linear fin model (Eq. 25) meaningless
    max_deflection_deg: float = _f("deg", gt=0.0, le=45.0)
    # [bound] 0 leaves the fins out of the potential flow; 1 is the ideal strip value (the strip
    # sum of fin pairs already ignores the pairs' interference, which only lowers it)
    added_mass_efficiency: float = _f(
        "-", ge=0.0, le=1.0, doc="eta_f, fraction of the strip-theory fin added mass in M_rr")


@dataclass(frozen=True)
class Thruster:
    # [bound] positions: MAX_LENGTH from the nose and from the centreline
    station: float = _f("m", ge=0.0, le=MAX_LENGTH, doc="eps of the propulsor")
    y: float = _f("m", ge=-MAX_LENGTH, le=MAX_LENGTH)
    z: float = _f("m", ge=-MAX_LENGTH, le=MAX_LENGTH)
    # [bound] 1e7 N is 20 times the largest jet engine (~0.5 MN); airship propulsors are kN
    max_thrust: float = _f("N", gt=0.0, le=1e7)
    # [bound] a swivel from straight ahead to straight back
    max_vector_angle_deg: float = _f("deg", ge=0.0, le=180.0)


@dataclass(frozen=True)
class Actuators:
    """First-order lag with a rate limit for each actuator group (the environment layer's
    actuator model; the physics takes the actual positions as inputs)."""

    # [bound] time constants: 1e3 s, a lag far longer than any 60 s episode (servos and engines
    # are 0.1-2 s). Rates: 1e5 deg/s (full travel in under a millisecond, i.e. no limit at any
    # time step) and 1e10 N/s (the largest max_thrust, 1e7 N, in a millisecond)
    surface_time_constant: float = _f("s", gt=0.0, le=1e3, doc="elevator and rudder servo lag")
    surface_rate_deg_s: float = _f("deg/s", gt=0.0, le=1e5,
                                   doc="elevator and rudder rate limit")
    thrust_time_constant: float = _f("s", gt=0.0, le=1e3, doc="propulsor thrust lag")
    thrust_rate: float = _f("N/s", gt=0.0, le=1e10, doc="thrust rate limit per propulsor")
    vector_time_constant: float = _f("s", gt=0.0, le=1e3, doc="thrust-vector swivel lag")
    vector_rate_deg_s: float = _f("deg/s", gt=0.0, le=1e5,
                                  doc="thrust-vector swivel rate limit")


@dataclass(frozen=True)
class MassComponent:
    """One contribution to the mass distribution.

    ``kind``:

    * ``"shell"``: spread over the envelope surface (per unit length proportional to
      2 pi R sqrt(1 + R'^2)), a thin ring of radius R about the axis;
    * ``"volume"``: spread over the hull volume (per unit length proportional to S), a uniform
      disc of radius R;
    * ``"segment"``: uniform per unit length over ``[start, end]``, concentrated at ``(y, z)``;
    * ``"fins"``: uniform per unit area over the fin planforms.

    ``start``, ``end``, ``y`` and ``z`` are used by ``"segment"`` only and must be 0 otherwise.
    """

    name: str = field(metadata={"doc": "label"})
    kind: str = field(metadata={"choices": ("shell", "volume", "segment", "fins")})
    # [bound] 1e10 kg is ten times the air displaced by the largest hull the schema admits (a
    # 1000 m sphere, 5.2e8 m^3, at 2 kg/m^3); the Hindenburg's gross mass was ~2.2e5 kg
    mass: float = _f("kg", gt=0.0, le=1e10)
    # [bound] positions: MAX_LENGTH (the cross-field check keeps segments on the hull)
    start: float = _f("m", ge=0.0, le=MAX_LENGTH)
    end: float = _f("m", ge=0.0, le=MAX_LENGTH)
    y: float = _f("m", ge=-MAX_LENGTH, le=MAX_LENGTH)
    z: float = _f("m", ge=-MAX_LENGTH, le=MAX_LENGTH)


@dataclass(frozen=True)
class Airship:
    meta: Meta
    environment: Environment
    hull: Hull
    structure: Structure
    aerodynamics: Aerodynamics
    fins: Fins
    thrusters: tuple[Thruster, ...]
    mass_components: tuple[MassComponent, ...]
    actuators: Actuators
    source: str = field(default="", metadata={"internal": True})
    # optional [uncertainty] table: (path, low, high) per uncertain input, e.g.
    # ("aerodynamics.fin_lift_slope_3d", 2.2, 3.4); paths as in the loader's error messages
    uncertainty: tuple[tuple[str, float, float], ...] = field(
        default=(), metadata={"internal": True})

    @property
    def total_mass(self) -> float:
        """Sum of the mass components [kg]."""
        return float(sum(c.mass for c in self.mass_components))
