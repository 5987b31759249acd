"""Frozen, typed dataclasses for one airship's physical parameters.

The TOML file is the only source of numbers: nothing here has a physical default. Each field
carries its unit and its admissible range in ``metadata``; :mod:`airship_gym.params.io` reads
those to validate a file and to name the offending key in its error messages.

Longitudinal positions are stations ``eps`` measured from the nose along the undeformed
centreline, as in the paper (Fig. 6). Lateral and vertical offsets are body-frame ``y`` (to
starboard) and ``z`` (down) from the centreline. The body frame origin, the centre of volume, is
computed from the hull profile, so no position in the file depends on it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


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
    air_density: float = _f("kg/m^3", gt=0.0, le=2.0)
    gravity: float = _f("m/s^2", gt=0.0, le=30.0)


@dataclass(frozen=True)
class Hull:
    """Hull of revolution.

    ``profile`` selects the radius law R(eps):

    * ``"elliptic_power"``: elliptic forebody and power-law afterbody (parameter sheet Sec. 3)::

          R = R_m sqrt(1 - ((x_m - eps)/x_m)^2)              0 <= eps <= x_m
          R = R_m (1 - ((eps - x_m)/(L - x_m))^2)^tail_exponent   x_m < eps <= L

    * ``"ellipsoid"``: R = R_m sqrt(1 - (2 eps/L - 1)^2) (``max_radius_station`` must be 0.5 and
      ``tail_exponent`` 0.5, which makes the general law above reduce to it).
    """

    profile: str = field(metadata={"choices": ("elliptic_power", "ellipsoid")})
    length: float = _f("m", gt=0.0, le=1000.0)
    max_radius: float = _f("m", gt=0.0)
    max_radius_station: float = _f("-", gt=0.0, lt=1.0, doc="x_m / L")
    tail_exponent: float = _f("-", gt=0.0, le=2.0)
    viscous_start: float = _f("m", gt=0.0, doc="eps_V, start of the viscous crossflow region")

    def radius(self, eps):
        """R(eps) [m] at stations ``eps`` [m] from the nose (0 outside the hull)."""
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


@dataclass(frozen=True)
class Structure:
    envelope_ET: float = _f("N/m", gt=0.0, doc="envelope modulus x thickness")
    internal_pressure: float = _f("Pa", gt=0.0, doc="envelope overpressure (wrinkling moment)")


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
    root_le_station: float = _f("m", ge=0.0)
    root_chord: float = _f("m", gt=0.0)
    tip_chord: float = _f("m", gt=0.0)
    tip_le_offset: float = _f("m", doc="tip leading edge aft of the root leading edge")
    semispan: float = _f("m", gt=0.0, doc="b: centreline to fin tip")
    flap_chord: float = _f("m", gt=0.0, doc="c_f: control-surface chord at the trailing edge")
    max_deflection_deg: float = _f("deg", gt=0.0, le=45.0)


@dataclass(frozen=True)
class Thruster:
    station: float = _f("m", ge=0.0, doc="eps of the propulsor")
    y: float = _f("m")
    z: float = _f("m")
    max_thrust: float = _f("N", gt=0.0)
    max_vector_angle_deg: float = _f("deg", ge=0.0, le=180.0)


@dataclass(frozen=True)
class Actuators:
    """First-order lag with a rate limit for each actuator group (the environment layer's
    actuator model; the physics takes the actual positions as inputs)."""

    surface_time_constant: float = _f("s", gt=0.0, doc="elevator and rudder servo lag")
    surface_rate_deg_s: float = _f("deg/s", gt=0.0, doc="elevator and rudder rate limit")
    thrust_time_constant: float = _f("s", gt=0.0, doc="propulsor thrust lag")
    thrust_rate: float = _f("N/s", gt=0.0, doc="thrust rate limit per propulsor")
    vector_time_constant: float = _f("s", gt=0.0, doc="thrust-vector swivel lag")
    vector_rate_deg_s: float = _f("deg/s", gt=0.0, doc="thrust-vector swivel rate limit")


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
    mass: float = _f("kg", gt=0.0)
    start: float = _f("m", ge=0.0)
    end: float = _f("m", ge=0.0)
    y: float = _f("m")
    z: float = _f("m")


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

    @property
    def total_mass(self) -> float:
        """Sum of the mass components [kg]."""
        return float(sum(c.mass for c in self.mass_components))
