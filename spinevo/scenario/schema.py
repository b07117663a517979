"""The scenario file schema: every key, its unit, accepted unit suffixes, default and range.

This table is the single source of truth for the scenario format.  The loader validates against
it and :func:`reference_markdown` renders it into ``docs/scenario_format.md`` (a test checks that
the document matches, so the reference cannot drift from the code).

Keys are stored under their SI name (``initial.spin_period`` in s).  A file may instead spell a
key with a unit suffix (``spin_period_min``); the value is converted to SI on load.  Keys sharing
a ``group`` are alternatives for one quantity: a table may set at most one of them, and a file
that sets one replaces whichever member of the group it inherits through ``extends``.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

from spinevo.errors import SpinevoError

SCHEMA_VERSION = "spinevo.scenario/1"

#: Julian year [s] (IAU): the unit behind every ``_yr`` suffix.
JULIAN_YEAR_S = 365.25 * 86400.0

#: Unit suffixes accepted on non-SI keys: suffix -> (unit label, factor to the SI unit).
SUFFIXES: dict[str, tuple[str, float]] = {
    "_min": ("min", 60.0),
    "_h": ("h", 3600.0),
    "_d": ("d", 86400.0),
    "_yr": ("yr", JULIAN_YEAR_S),  # Julian year
    "_deg": ("deg", math.pi / 180.0),
    "_rpm": ("rev/min", 2.0 * math.pi / 60.0),
    "_deg_s": ("deg/s", math.pi / 180.0),
    "_km": ("km", 1000.0),
}

#: Satellite models a scenario can name.  "rigid" needs explicit principal inertias; the others
#: are structural models built by ``spinevo.structure`` (inertias derived unless overridden).
SATELLITE_MODELS = ("rigid", "asymmetric", "symmetric", "goes-like")
FLEXIBLE_MODELS = ("asymmetric", "symmetric", "goes-like")
DISSIPATION_LAWS = ("none", "viscous", "constant_q", "bouc_wen")
#: Observing sites an [[observation]] can name (the registry of spinevo.observation.geometry;
#: a test checks the two agree — the scenario layer does not import the observation layer).
SITE_NAMES = ("geocenter", "lowell_anderson_mesa", "lowell_mars_hill", "amos_haleakala")

#: Surface materials of ``spinevo.environment.optics.DEFAULT_MATERIALS`` (a test keeps them in step):
#: each may be overridden by a ``[satellite.optics.<material>]`` table.
MATERIALS = ("solar_cell", "panel_back", "mli", "white_sail", "black_sail", "cfrp", "absorber")


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED = _Required()


class ScenarioError(SpinevoError, ValueError):
    """A scenario file (or override) is invalid.

    The message is one paragraph naming the file, the dotted key, the value received, what was
    expected and, for a misspelled key, the closest valid key ("did you mean ...?").
    """

    def __init__(self, message: str, *, file: str = "", key: str = "", value=None,
                 expected: str = "") -> None:
        super().__init__(message)
        self.file = file
        self.key = key
        self.value = value
        self.expected = expected


@dataclass(frozen=True)
class Key:
    """One scenario key.

    Parameters
    ----------
    path : str
        Dotted SI key, e.g. ``"initial.spin_period"`` (the spelling without suffix).
    kind : str
        ``"float"``, ``"int"``, ``"bool"``, ``"str"``, ``"choice"``, ``"vector3"`` (three
        numbers > 0 in ``unit``; for ``satellite.inertia`` also the triangle inequality),
        ``"vector2"`` (two finite numbers of any sign in ``unit``),
        ``"quaternion"``, ``"utc"`` or ``"tle"`` (the two lines of a two-line element set).
    unit : str
        SI unit of the stored value ("" for dimensionless, "-" for non-numeric).
    doc : str
        One-line description (rendered into the reference).
    default : object
        ``REQUIRED``, ``None`` (optional, no value) or the default value in SI units.
    suffixes : tuple of str
        Accepted unit suffixes (keys of :data:`SUFFIXES`).
    bare : bool
        Whether the suffix-less SI spelling is accepted.
    choices : tuple of str
        Allowed values for ``kind == "choice"``.
    minimum, maximum : float or None
        Bounds of the SI value; ``open_min``/``open_max`` make them strict.
    group : str
        Name of a set of alternative keys for one quantity (at most one per table).
    default_doc : str
        Text shown as the default when it is computed or conditional.
    """

    path: str
    kind: str
    unit: str
    doc: str
    default: object = None
    suffixes: tuple = ()
    bare: bool = True
    choices: tuple = ()
    minimum: float | None = None
    maximum: float | None = None
    open_min: bool = False
    open_max: bool = False
    group: str = ""
    default_doc: str = ""

    @property
    def section(self) -> str:
        return self.path.rpartition(".")[0]

    @property
    def name(self) -> str:
        return self.path.rpartition(".")[2]

    def spellings(self) -> tuple[str, ...]:
        """Every key name accepted in a file for this quantity."""
        names = (self.name,) if self.bare else ()
        return names + tuple(self.name + s for s in self.suffixes)

    def factor(self, spelling: str) -> float:
        """Factor converting a value given under ``spelling`` to SI."""
        suffix = spelling[len(self.name):]
        return SUFFIXES[suffix][1] if suffix else 1.0

    def unit_of(self, spelling: str) -> str:
        suffix = spelling[len(self.name):]
        return SUFFIXES[suffix][0] if suffix else self.unit

    def expectation(self, spelling: str | None = None) -> str:
        """What a valid value looks like, phrased in the unit of ``spelling``."""
        spelling = spelling or self.name
        if self.kind == "choice":
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "bool":
            return "true or false"
        if self.kind == "str":
            return "a string"
        if self.kind == "utc":
            return "an ISO 8601 UTC time such as '2014-06-01T00:00:00Z'"
        if self.kind == "vector3":
            return "an array of 3 finite numbers > 0" + _unit_note(self.unit)
        if self.kind == "vector2":
            return "an array of 2 finite numbers" + _unit_note(self.unit)
        if self.kind == "tle":
            return ("the two lines of a two-line element set, [\"1 ...\", \"2 ...\"] (69 characters each, "
                    "with their checksums)")
        if self.kind == "quaternion":
            return ("an array of 4 finite numbers [w, x, y, z] (scalar first) with norm 1 "
                    "within 1e-6")
        what = "an integer" if self.kind == "int" else "a finite number"
        return what + self.range_text(self.factor(spelling)) + _unit_note(self.unit_of(spelling))

    def range_text(self, factor: float = 1.0) -> str:
        parts = []
        if self.minimum is not None:
            parts.append(("> " if self.open_min else ">= ") + _fmt(self.minimum / factor))
        if self.maximum is not None:
            parts.append(("< " if self.open_max else "<= ") + _fmt(self.maximum / factor))
        return (" " + " and ".join(parts)) if parts else ""


def _unit_note(unit: str) -> str:
    return f" [{unit}]" if unit and unit != "-" else ""


def _fmt(x: float) -> str:
    return f"{x:.6g}"


_HALF_PI = math.pi / 2.0
_TIME = ("_min", "_h", "_d", "_yr")


def _goes_key(name: str, kind: str, unit: str, default, doc: str, **bounds) -> Key:
    """Optional [satellite.goes] key: a field of spinevo.structure.goes.GoesParameters.

    ``bounds`` (Key fields: minimum, maximum, suffixes, ...) replace the default range: > 0 for
    a float, >= 1 for an int, none for a vector."""
    if default is None:
        shown = "none"
    elif isinstance(default, tuple):
        shown = "[" + ", ".join(_fmt(v) for v in default) + "]"
    else:
        shown = _fmt(default)
    if not bounds and kind in ("float", "int"):
        bounds = dict(minimum=1.0) if kind == "int" else dict(minimum=0.0, open_min=True)
    return Key(f"satellite.goes.{name}", kind, unit, doc, default_doc=f"{shown} (model default)",
               **bounds)


#: The GOES-like model's overridable assumptions (``spinevo.structure.goes.GoesParameters``,
#: whose module documents each default's reasoning); a test keeps names and defaults in step.
#: Not here: ``joint`` and ``joint_k`` — the hinge law is the [satellite.joint] table.
_GOES_KEYS = (
    _goes_key("bus_mass", "float", "kg", 930.0, "Mass of the rigid box bus."),
    _goes_key("bus_size", "vector3", "m", (2.0, 2.0, 2.3), "Bus box edges (x, y, z) in the "
              "structure axes (y along the array/boom line)."),
    _goes_key("wing_length", "float", "m", 4.8, "Length of the solar-array panels along y."),
    _goes_key("wing_width", "float", "m", 2.2, "Width of the solar-array wing along x."),
    _goes_key("yoke_length", "float", "m", 1.0, "Yoke between the bus hinge and the panels."),
    _goes_key("wing_mass", "float", "kg", 60.0, "Wing mass (rails plus panel mass spread over "
              "the nodes; at least the rail mass)."),
    _goes_key("wing_elements", "int", "", 6, "Beam elements along each wing rail."),
    _goes_key("wing_rail_width", "float", "m", 0.06, "Width of the wing rails' rectangular "
              "aluminium section."),
    _goes_key("wing_rail_thickness", "float", "m", 0.012, "Thickness of the wing rails' "
              "section."),
    _goes_key("boom_length", "float", "m", 10.0, "Length of the solar-sail boom along -y."),
    _goes_key("boom_mass", "float", "kg", 5.0, "Mass of the boom."),
    _goes_key("sail_mass", "float", "kg", 10.0, "Solar-sail mass lumped at the boom tip."),
    _goes_key("sail_width", "float", "m", 2.0, "Width of the sail's cross bar at the boom tip."),
    _goes_key("boom_E_I", "float", "N m^2", 3.9e4, "Bending stiffness EI of the boom."),
    _goes_key("boom_elements", "int", "", 6, "Beam elements along the boom."),
    _goes_key("n_modes", "int", "", 6, "Fixed-interface modes kept per appendage."),
    _goes_key("array_angle", "float", "rad", 0.0, "Array angle (cant): the whole wing (yoke, "
              "panels, hinge axes) turned about the array/boom line +y, right-handed, from the "
              "reference (cells facing +z); it changes the structure's inertia and principal axes.",
              suffixes=("_deg",), minimum=-math.pi, maximum=math.pi),
    _goes_key("boom_offset", "vector2", "m", (0.0, 0.0), "(x, z) of the boom root on the bus's "
              "-y face, from the y line through the bus centre (a sail offset); inside the face."),
    _goes_key("bus_aspect", "float", "", None, "z/x edge ratio of the bus faces carrying wing "
              "and boom: the x and z edges become sqrt(A / bus_aspect) and sqrt(A bus_aspect), "
              "A = x edge * z edge of bus_size (same face area, y edge and mass); none: bus_size "
              "as given (2.3 / 2.0 = 1.15).", minimum=0.0, open_min=True),
)

def _optics_part(name: str, default: str, doc: str) -> Key:
    """[satellite.optics] key naming the material of one part of the facet model."""
    return Key(f"satellite.optics.{name}", "choice", "-", doc, default=default, choices=MATERIALS)


def _material_keys(material: str) -> tuple[Key, ...]:
    """The optional optical overrides of one material (unset: the material's default value)."""
    dflt = "the material's default (spinevo.environment.optics)"
    return (
        Key(f"satellite.optics.{material}.rho_s", "float", "", "Specular reflectance rho_s "
            "(rho_s + rho_d <= 1: the absorbed part alpha = 1 - rho_s - rho_d is >= 0).",
            minimum=0.0, maximum=1.0, default_doc=dflt),
        Key(f"satellite.optics.{material}.rho_d", "float", "", "Diffuse (Lambertian) "
            "reflectance rho_d.", minimum=0.0, maximum=1.0, default_doc=dflt),
        Key(f"satellite.optics.{material}.emissivity", "float", "", "Infrared emissivity of the "
            "side made of this material (the absorbed flux is re-emitted at once, split between "
            "a facet's two sides in proportion to their emissivities).", minimum=0.0,
            maximum=1.0, default_doc=dflt),
    )


#: Sections of the per-material override tables (all alike: the reference shows the first).
MATERIAL_TABLES = tuple(f"satellite.optics.{m}" for m in MATERIALS)

_SOLAR_KEYS = (
    Key("environment.solar.enabled", "bool", "-", "Apply the solar radiation torque (absorbed, "
        "specular, diffuse reflection and instantaneous thermal re-emission on the facet model "
        "built from the structure; spinevo.environment). Needs epoch_utc and a structural "
        "satellite.model.", default=False),
    Key("environment.solar.eclipses", "bool", "-", "Earth's shadow along [environment.orbit] "
        "(conical umbra and penumbra): no torque in umbra.", default=True),
    Key("environment.solar.shadowing", "bool", "-", "Facet self-shadowing (array, bus, boom and "
        "sail shading one another): each facet's lit fraction, sampled at 8 x 8 points per facet "
        "on a grid of body-frame Sun directions once per run and interpolated in the torque "
        "(spinevo.environment.shadowing); in the averaged method inside the phase-space "
        "average too.", default=False),
    Key("environment.solar.shadow_step", "float", "rad", "Grid step of the self-shadowing table "
        "over body-frame Sun directions (polar angle and azimuth).", default=math.radians(3.0),
        suffixes=("_deg",), minimum=0.0, maximum=math.radians(15.0), open_min=True,
        default_doc="3 deg"),
    Key("environment.solar.sun_step", "float", "s", "Node spacing of the Sun table (astropy's "
        "built-in ephemeris tabulated once over the run, cubic Hermite in between).",
        default=86400.0, suffixes=("_h", "_d"), minimum=0.0, maximum=864000.0, open_min=True),
    Key("environment.solar.sail_area", "float", "m^2", "Solar-sail area of the GOES-like facet "
        "layout (spinevo.environment.facets.goes_layout; flat sail at the boom tip).",
        default=5.0, minimum=0.0, open_min=True),
    Key("environment.solar.boom_radius", "float", "m", "Circumradius of the GOES-like sail "
        "boom's prism.", default=0.05, minimum=0.0, open_min=True),
    Key("environment.solar.boom_sides", "int", "", "Lateral faces of the GOES-like sail boom's "
        "prism.", default=4, minimum=3.0),
    Key("environment.solar.H_factor", "float", "", "Law 'bouc_wen' with the torque on: the "
        "dissipation table gets |H| rows over [H0 / H_factor, H0 H_factor] around the initial "
        "|H| (H0; the rows H0 / H_factor, H0, H0 H_factor; spinevo.run.assembly.solar_H_range; the "
        "top row must stay within the hinges' quasi-static range); beyond them the law "
        "extrapolates as a power law in |H| and the run ends with status 'extrapolated'.", default=3.0,
        minimum=1.0, open_min=True),
)

_ORBIT_KEYS = (
    Key("environment.orbit.period", "float", "s", "Orbital period (Keplerian two-body orbit "
        "about the Earth, elements fixed at the epoch).", default=1456.0 * 60.0,
        suffixes=("_min", "_h", "_d"), minimum=0.0, open_min=True, group="orbit_size",
        default_doc="1456 min (GOES-8 graveyard, KeplerOrbit.goes8_graveyard)"),
    Key("environment.orbit.semi_major_axis", "float", "m", "Semi-major axis, instead of the "
        "period.", suffixes=("_km",), minimum=6_378_136.6, open_min=True, group="orbit_size",
        default_doc="from the period"),
    Key("environment.orbit.eccentricity", "float", "", "Eccentricity.", default=0.0,
        minimum=0.0, maximum=0.9),
    Key("environment.orbit.inclination", "float", "rad", "Inclination to the J2000 equator.",
        default=math.radians(10.9), suffixes=("_deg",), minimum=0.0, maximum=math.pi,
        default_doc="10.9 deg (GOES-8 graveyard)"),
    Key("environment.orbit.raan", "float", "rad", "Right ascension of the ascending node.",
        default=0.0, suffixes=("_deg",)),
    Key("environment.orbit.arg_perigee", "float", "rad", "Argument of perigee.", default=0.0,
        suffixes=("_deg",)),
    Key("environment.orbit.mean_anomaly", "float", "rad", "Mean anomaly at the epoch.",
        default=0.0, suffixes=("_deg",)),
    Key("environment.orbit.tle", "tle", "-", "A two-line element set instead of the Keplerian "
        "elements (set none of them with it): propagated by SGP4 (the sgp4 package; J2-J4, and "
        "lunisolar terms above a 225-min period) from the TLE's epoch, TEME rotated to the "
        "J2000/ICRS axes by astropy, tabulated once over the run "
        "(spinevo.environment.orbit.tle_orbit).", group="orbit_size", default_doc="none"),
)

_OPTICS_KEYS = (
    _optics_part("bus", "mli", "Material of the bus box's six faces."),
    _optics_part("array_front", "solar_cell", "Material of the solar-array panels' front "
                 "(cell) side (seed models: of every panel's front)."),
    _optics_part("array_back", "panel_back", "Material of the array panels' back side."),
    _optics_part("sail_front", "white_sail", "Material of the GOES-like sail's +z side."),
    _optics_part("sail_back", "black_sail", "Material of the sail's -z side."),
    _optics_part("boom", "cfrp", "Material of the GOES-like sail boom."),
    *(k for m in MATERIALS for k in _material_keys(m)),
)

#: Every key of the format, in document order.
KEYS: tuple[Key, ...] = (
    Key("name", "str", "-", "Short scenario name (recorded in results).",
        default_doc="file name stem"),
    Key("description", "str", "-", "Free text.", default=""),
    Key("epoch_utc", "utc", "-", "Epoch of t = 0 as an ISO 8601 UTC time, quoted or a TOML "
        "datetime (normalised to 'YYYY-MM-DDTHH:MM:SS[.ffffff]Z'; no offset means UTC); none means "
        "times are relative only."),
    # --- satellite
    Key("satellite.model", "choice", "-", "Satellite model: 'rigid' (inertias only) or a "
        "structural model built by spinevo.structure.", default=REQUIRED, choices=SATELLITE_MODELS),
    Key("satellite.inertia", "vector3", "kg m^2", "Principal inertias (I_1, I_2, I_3) along the "
        "body axes B; positive and obeying the triangle inequality I_i <= I_j + I_k.",
        default_doc="required for 'rigid'; otherwise derived from the structure"),
    Key("satellite.mass", "float", "kg", "Total mass: informational (part of the content "
        "and digest; the evolution uses the inertias, the structure its own masses).",
        minimum=0.0, open_min=True),
    *_GOES_KEYS,
    *_OPTICS_KEYS,
    Key("satellite.joint.stiffness", "float", "N m/rad", "Linear rotational stiffness k of "
        "each appendage hinge axis (in parallel with the Bouc-Wen element, if any).",
        default=0.0, minimum=0.0),
    Key("satellite.joint.damping", "float", "N m s/rad", "Viscous damping c of each hinge axis.",
        default=0.0, minimum=0.0),
    Key("satellite.joint.bouc_wen.stiffness", "float", "N m/rad", "Stiffness k of the Bouc-Wen "
        "element: moment a k u + (1 - a) k z.", default=REQUIRED, minimum=0.0, open_min=True),
    Key("satellite.joint.bouc_wen.beta", "float", "", "Bouc-Wen shape parameter beta.",
        default=REQUIRED),
    Key("satellite.joint.bouc_wen.gamma", "float", "", "Bouc-Wen shape parameter gamma "
        "(a hinge needs beta >= |gamma|: a non-negative dissipation rate for every motion; "
        "bounded z alone needs only beta + gamma > 0 and beta >= 0).", default=REQUIRED),
    Key("satellite.joint.bouc_wen.n", "float", "", "Bouc-Wen sharpness of yield n.",
        default=1.0, minimum=1.0),
    Key("satellite.joint.bouc_wen.a", "float", "", "Ratio a of post-yield to pre-yield "
        "stiffness.", default=0.5, minimum=0.0, maximum=1.0, open_min=True, open_max=True),
    Key("satellite.joint.bouc_wen.A", "float", "", "Bouc-Wen amplitude parameter A.",
        default=1.0, minimum=0.0, open_min=True),
    Key("satellite.joint.bouc_wen.yield_angle", "float", "rad", "Yield rotation u_y: the hinge "
        "angle scale at which the hysteretic moment saturates (the seed paper's case is 1 rad).",
        default=REQUIRED, suffixes=("_deg",), minimum=0.0, open_min=True),
    # --- initial spin state
    Key("initial.spin_rate", "float", "rad/s", "Initial angular speed |omega_BN_B|.",
        suffixes=("_rpm", "_deg_s"), minimum=0.0, open_min=True, group="spin",
        default_doc="one of spin_rate / spin_period is required"),
    Key("initial.spin_period", "float", "s", "Initial spin period 2 pi / |omega_BN_B|.",
        suffixes=("_min", "_h", "_d"), minimum=0.0, open_min=True, group="spin",
        default_doc="one of spin_rate / spin_period is required"),
    Key("initial.nutation", "float", "rad", "Initial angle between H and the major "
        "(largest-inertia) axis, with H in the plane of the major and minor axes.",
        suffixes=("_deg",), minimum=0.0, maximum=_HALF_PI, group="nutation",
        default_doc="one of nutation / dynamic_inertia_ratio is required"),
    Key("initial.dynamic_inertia_ratio", "float", "", "Initial I_d / I_max with I_d = "
        "|H|^2 / (2 T); must lie in [I_min/I_max, 1].", minimum=0.0, maximum=1.0,
        open_min=True, group="nutation",
        default_doc="one of nutation / dynamic_inertia_ratio is required"),
    Key("initial.regime", "choice", "-", "Expected regime: 'SAM' (short-axis mode, I_d > I_int) "
        "or 'LAM' (long-axis mode, I_d < I_int); checked against the nutation.",
        choices=("LAM", "SAM"), default_doc="not checked"),
    Key("initial.spin_sense", "choice", "-", "Sense of the initial rotation relative to the body: "
        "'positive' puts H on the +major (and +minor) principal axis side, 'negative' reverses omega "
        "(the same spin state run backwards: a body-fixed windmill torque that spins the positive "
        "sense up spins the negative one down).", choices=("positive", "negative"), default="positive"),
    Key("initial.q_BN", "quaternion", "", "Initial attitude, scalar-first quaternion mapping N "
        "components into B (normalised on load).", default=(1.0, 0.0, 0.0, 0.0)),
    # --- dissipation
    Key("dissipation.law", "choice", "-", "Dissipated power law P_d(spin state). Setting it in "
        "a file discards the [dissipation] table inherited through extends.",
        default=REQUIRED, choices=DISSIPATION_LAWS),
    Key("dissipation.kappa", "float", "W/rad^2", "Viscous nutation law P_d = kappa theta^2 "
        "(law = 'viscous').", minimum=0.0, open_min=True, group="viscous",
        default_doc="law 'viscous': one of kappa / relaxation_time"),
    Key("dissipation.relaxation_time", "float", "s", "Viscous law calibrated by its small-angle "
        "nutation e-folding time tau: kappa = H^2 (I_max - I_int) / (tau I_max I_int) at the "
        "initial |H| (law = 'viscous').", suffixes=_TIME[1:], minimum=0.0, open_min=True,
        group="viscous", default_doc="law 'viscous': one of kappa / relaxation_time"),
    Key("dissipation.Q", "float", "", "Quality factor of the constant-Q anelastic law "
        "(law = 'constant_q').", minimum=0.0, open_min=True,
        default_doc="required for law 'constant_q'"),
    Key("dissipation.rigidity", "float", "Pa", "Shear modulus mu of the constant-Q law.",
        minimum=0.0, open_min=True, default_doc="required for law 'constant_q'"),
    Key("dissipation.density", "float", "kg/m^3", "Density rho of the constant-Q law.",
        minimum=0.0, open_min=True, default_doc="required for law 'constant_q'"),
    Key("dissipation.radius", "float", "m", "Characteristic radius r of the constant-Q law.",
        minimum=0.0, open_min=True, default_doc="required for law 'constant_q'"),
    Key("dissipation.shape_factor", "float", "", "Geometry factor K of the constant-Q law: "
        "P_d = K rho^2 r^7 omega^5 sin^2(theta) / (mu Q).", minimum=0.0, open_min=True,
        default_doc="0.01 for law 'constant_q'"),
    Key("dissipation.slosh.coupling", "float", "N m s", "Optional fuel-slosh sink added to the "
        "law: viscous coupling c of a spherical propellant slug to its tank (weak coupling: "
        "P_d += c |omega_perp|^2, omega_perp the body rate's part normal to H; "
        "spinevo.dissipation.slosh).", default=REQUIRED, minimum=0.0, open_min=True),
    Key("dissipation.slosh.slug_inertia", "float", "kg m^2", "Slug inertia J (e.g. 2/5 m_f R^2 "
        "for m_f kg of propellant in a tank of radius R): sets the validity check (c/J)/omega_min "
        "<= 0.1 of the weak-coupling law.", default=REQUIRED, minimum=0.0, open_min=True),
    Key("dissipation.table_points", "int", "", "Law 'bouc_wen': resolution n of the "
        "dissipation table over I_d; per regime (LAM, SAM) n nodes geometric toward the "
        "principal axis plus n Chebyshev nodes (up to 4 n nodes; spinevo.run.assembly."
        "table_grid), each a quasi-static Bouc-Wen solve of the structure run to its steady "
        "(shaken-down) loop (spinevo.dissipation.table; 0.09-0.19 s each for the GOES-like model "
        "on one core with the hinges' geometric stiffness, ~3.5 s for its 32 nodes); the table is "
        "cached by structure digest under $SPINEVO_CACHE or ~/.cache/spinevo. A largest body rate "
        "of the initial tumble (over its torque-free orbit) above 0.1 of the first appendage mode "
        "is warned about (the quasi-static table's error grows like the square of that ratio).", minimum=2.0,
        default_doc="6 for law 'bouc_wen'"),
    # --- environment
    *_SOLAR_KEYS,
    *_ORBIT_KEYS,
    # --- solver
    Key("solver.method", "choice", "-", "'full' resolves every rotation; 'averaged' steps the "
        "slow variables over torque-free cycles; 'hybrid' (solar torque) is averaged where the "
        "averaging holds and full where it does not (slow rotation), spinevo.evolve.hybrid.",
        default="full", choices=("full", "averaged", "hybrid")),
    Key("solver.rtol", "float", "", "Relative tolerance of the integrator.", default=1e-9,
        minimum=0.0, maximum=1.0, open_min=True, open_max=True),
    Key("solver.atol", "float", "", "Absolute tolerance of the integrator, relative to each state "
        "component's natural scale (see spinevo.evolve.SolverSettings).",
        default=1e-12, minimum=0.0, open_min=True),
    Key("solver.horizon", "float", "s", "Simulated time span t_end.", default=REQUIRED,
        suffixes=_TIME, minimum=0.0, open_min=True),
    Key("solver.save_every", "float", "s", "Interval between saved states (at most 1e7 saves).",
        suffixes=_TIME, minimum=0.0, open_min=True, default_doc="horizon / 1000"),
    Key("solver.max_step", "float", "s", "Largest integrator step.", suffixes=_TIME,
        minimum=0.0, open_min=True, default_doc="integrator's choice"),
    # --- output
    Key("output.plots", "bool", "-", "Write the standard PNG plots.", default=True),
    Key("output.light_curve", "bool", "-", "Compute the synthetic light curves of the "
        "[[observation]] windows (at least one is then required; needs epoch_utc and a "
        "structural satellite.model for the facets).", default=False),
    Key("output.max_frames", "int", "", "Largest number of frames streamed to Rerun "
        "(decimation).", default=2000, minimum=2.0),
    # --- flexible windows (array of tables)
    Key("flexible_window.start", "float", "s", "Start of a flexible (Exudyn) window after the "
        "epoch.", default=REQUIRED, suffixes=_TIME, minimum=0.0),
    Key("flexible_window.duration", "float", "s", "Length of the flexible window.",
        default=REQUIRED, suffixes=("_min", "_h"), minimum=0.0, open_min=True),
    # --- observation windows (array of tables)
    Key("observation.epoch_utc", "utc", "-", "UTC of the window start (the first exposure opens "
        "then; give this or start).", group="observation_when"),
    Key("observation.start", "float", "s", "Time of the window start after the scenario's "
        "epoch (give this or epoch_utc).", suffixes=_TIME, minimum=0.0,
        group="observation_when"),
    Key("observation.duration", "float", "s", "Length of the observation window.",
        default=REQUIRED, suffixes=("_min", "_h", "_d"), minimum=0.0, open_min=True),
    Key("observation.cadence", "float", "s", "Interval between samples.", default=10.0,
        suffixes=("_min",), minimum=0.0, open_min=True),
    Key("observation.exposure", "float", "s", "Exposure time of each sample (the flux is "
        "averaged over it; at most the cadence).", default=0.0, minimum=0.0),
    Key("observation.site", "choice", "-", "Observing site (spinevo.observation.geometry.SITES; "
        "'geocenter' has no horizon and no daylight).", default=REQUIRED, choices=SITE_NAMES),
    Key("observation.noise", "float", "", "Relative photometric noise at the window's median "
        "flux (photon + read noise, seeded by the window index); 0 is noise-free.", default=0.0,
        minimum=0.0, maximum=1.0, open_max=True),
)

KEY_BY_PATH: dict[str, Key] = {k.path: k for k in KEYS}

#: Tables (dotted) that may appear, and which of them are arrays of tables.
TABLES = ("", "satellite", "satellite.goes", "satellite.optics", *MATERIAL_TABLES,
          "satellite.joint", "satellite.joint.bouc_wen", "initial",
          "dissipation", "dissipation.slosh", "environment", "environment.solar", "environment.orbit", "solver",
          "output", "flexible_window", "observation")
ARRAY_TABLES = ("flexible_window", "observation")
#: Keys handled by the loader, not stored in the resolved content.
LOADER_KEYS = ("extends",)
#: Keys that are not in a table because another key says the same: dotted name -> (where it
#: lives, why), turned into the "did you mean" hint.
REDIRECTS = {
    "satellite.goes.joint_k": ("satellite.joint.stiffness", "the hinge law of every appendage "
                               "is the [satellite.joint] table"),
    "satellite.goes.joint": ("satellite.joint", "the hinge law of every appendage is the "
                             "[satellite.joint] table"),
}

SECTION_TITLES = {
    "": "Top level",
    "satellite": "[satellite]",
    "satellite.goes": "[satellite.goes] (optional, model = 'goes-like' only: the GOES-like "
                      "structure's assumptions, spinevo.structure.goes)",
    "satellite.optics": "[satellite.optics] (optional: the material of each part of the facet "
                        "model, spinevo.environment.facets)",
    MATERIAL_TABLES[0]: "[satellite.optics.<material>] (optional, one table per material to "
                        "override: <material> is one of " + ", ".join(f"'{m}'" for m in MATERIALS)
                        + "; the keys below, shown for 'solar_cell', are alike for each)",
    **{t: f"[{t}]" for t in MATERIAL_TABLES[1:]},
    "environment": "[environment]",
    "environment.solar": "[environment.solar] (optional: the solar radiation torque, YORP)",
    "environment.orbit": "[environment.orbit] (optional: the satellite's orbit for the Sun's "
                         "parallax and Earth's shadow; defaults: GOES-8's graveyard orbit)",
    "satellite.joint": "[satellite.joint] (structural models only)",
    "satellite.joint.bouc_wen": "[satellite.joint.bouc_wen] (optional hysteresis of the joint)",
    "initial": "[initial]",
    "dissipation": "[dissipation]",
    "dissipation.slosh": "[dissipation.slosh] (optional fuel-slosh sink, added to any law)",
    "solver": "[solver]",
    "output": "[output]",
    "flexible_window": "[[flexible_window]] (optional, repeatable; structural models only)",
    "observation": "[[observation]] (optional, repeatable: light-curve windows, computed when "
                   "output.light_curve = true)",
}


def keys_in(section: str) -> tuple[Key, ...]:
    """Keys whose table is ``section`` (dotted, "" for the top level)."""
    return tuple(k for k in KEYS if k.section == section)


def subtables_of(section: str) -> tuple[str, ...]:
    """Names of the tables directly below ``section``."""
    prefix = section + "." if section else ""
    out = []
    for t in TABLES:
        if t and t.startswith(prefix) and "." not in t[len(prefix):]:
            out.append(t[len(prefix):])
    return tuple(out)


def spelling_map(section: str) -> dict[str, Key]:
    """Accepted key names in ``section`` -> their :class:`Key`."""
    return {s: k for k in keys_in(section) for s in k.spellings()}


def all_dotted_spellings() -> list[str]:
    """Every accepted dotted key name of the format (for cross-table suggestions)."""
    out = []
    for k in KEYS:
        for s in k.spellings():
            out.append(f"{k.section}.{s}" if k.section else s)
    return out


def suggest(name: str, section: str) -> str:
    """A "did you mean" hint for an unknown key ``name`` in table ``section`` ("" if none)."""
    redirect = REDIRECTS.get(f"{section}.{name}" if section else name)
    if redirect is not None:
        return f" Did you mean '{redirect[0]}'? ({redirect[1]})"
    local = list(spelling_map(section)) + list(subtables_of(section))
    if section == "":
        local += list(LOADER_KEYS)
    close = difflib.get_close_matches(name, local, n=1, cutoff=0.6)
    if close:
        full = f"{section}.{close[0]}" if section else close[0]
        return f" Did you mean '{full}'?"
    # The key may belong to another table (e.g. spin_period_min put under [solver]).
    candidates = all_dotted_spellings()
    by_leaf = {c.rpartition(".")[2]: c for c in candidates}
    close = difflib.get_close_matches(name, list(by_leaf), n=1, cutoff=0.75)
    if close:
        return f" Did you mean '{by_leaf[close[0]]}'?"
    return ""


def _default_text(k: Key) -> str:
    if k.default_doc:
        return k.default_doc
    if k.default is REQUIRED:
        return "**required**"
    if k.default is None:
        return "none"
    if isinstance(k.default, bool):
        return "true" if k.default else "false"
    if isinstance(k.default, str):
        return f"'{k.default}'" if k.default else "''"
    if isinstance(k.default, tuple):
        return "[" + ", ".join(_fmt(v) for v in k.default) + "]"
    return _fmt(k.default)


def _range_doc(k: Key) -> str:
    if k.kind == "choice":
        return ", ".join(f"'{c}'" for c in k.choices)
    if k.kind in ("float", "int"):
        text = k.range_text().strip()
        return text or "any finite"
    return {"bool": "true / false", "str": "string", "utc": "ISO 8601 UTC",
            "vector3": "3 numbers > 0" + (", triangle inequality"
                                          if k.path == "satellite.inertia" else ""),
            "vector2": "2 finite numbers",
            "quaternion": "4 numbers, norm 1 +- 1e-6",
            "tle": "2 strings (TLE lines 1 and 2)"}[k.kind]


def reference_markdown() -> str:
    """Render the key reference (one table per scenario table) as Markdown."""
    lines = []
    for section in TABLES:
        keys = keys_in(section)
        if not keys or section in MATERIAL_TABLES[1:]:
            continue
        lines.append(f"### {SECTION_TITLES[section]}")
        lines.append("")
        lines.append("| key | SI unit | unit suffixes | default | range | meaning |")
        lines.append("|---|---|---|---|---|---|")
        for k in keys:
            unit = k.unit if k.unit not in ("", "-") else ("1" if k.unit == "" else "-")
            sfx = ", ".join(f"`{k.name}{s}` ({SUFFIXES[s][0]})" for s in k.suffixes) or "-"
            name = f"`{k.name}`" if k.bare else f"`{k.name}{k.suffixes[0]}`"
            cells = [name, unit, sfx, _default_text(k), _range_doc(k), k.doc]
            lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
        lines.append("")
    return "\n".join(lines)


BEGIN_MARK = "<!-- BEGIN GENERATED KEY REFERENCE (python -m spinevo.scenario.schema FILE) -->"
END_MARK = "<!-- END GENERATED KEY REFERENCE -->"


def update_reference(path) -> bool:
    """Rewrite the generated block of the Markdown file ``path``; True if it changed."""
    from pathlib import Path
    p = Path(path)
    text = p.read_text(encoding="utf-8")
    head, _, rest = text.partition(BEGIN_MARK)
    _, _, tail = rest.partition(END_MARK)
    new = f"{head}{BEGIN_MARK}\n\n{reference_markdown()}\n{END_MARK}{tail}"
    if new != text:
        p.write_text(new, encoding="utf-8")
    return new != text


if __name__ == "__main__":  # pragma: no cover - maintenance entry point
    import sys
    for arg in sys.argv[1:]:
        print(arg, "updated" if update_reference(arg) else "unchanged")
