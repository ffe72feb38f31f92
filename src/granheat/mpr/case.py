"""An MPR case: heated surface, layer stack, moving bed, detector and frequency sweep.

The geometry follows S5-S6 and Fig. S6 of the paper: a harmonic heat flux is absorbed at the
surface of a stack of layers (Pyromark coating, steel sheet, stagnant air gap of thickness
D_air, so that R_NW = D_air/k_air) over a bed of particles in plug flow along the wall.
Coordinates: x along the flow (wall-parallel), y across the flow (wall-parallel), z into the
stack from the heated surface. All values are SI.
"""

import math
from dataclasses import dataclass, field, replace

from granheat.bounds import PRESSURE
from granheat.errors import ConfigError
from granheat.tomlconfig import Table, load_toml

STEFAN_BOLTZMANN = 5.670374419e-8  # W/m2/K4 (CODATA 2018, exact)

#: The conditions at the back face of the stack
BACK_BOUNDARIES = ("adiabatic", "isothermal", "semi-infinite")
BEAM_SHAPES = ("uniform", "gaussian")


class _ThermalBody:
    """Derived thermal properties of anything with conductivity, density, specific heat."""

    @property
    def volumetric_heat_capacity(self) -> float:
        """rho*c [J/m3/K]."""
        return self.density * self.specific_heat

    @property
    def diffusivity(self) -> float:
        """alpha = k/(rho c) [m2/s]."""
        return self.conductivity / self.volumetric_heat_capacity

    @property
    def effusivity(self) -> float:
        """e = sqrt(k rho c) [W s^0.5/m2/K]."""
        return math.sqrt(self.conductivity * self.volumetric_heat_capacity)


#: The properties of a layer and their units
LAYER_PROPERTIES = {"conductivity": "W/m/K", "density": "kg/m3", "specific_heat": "J/kg/K"}
#: the bed's fields a material gives, {field: (material property, unit)}; k_eff is the bed's
#: own (the quantity MPR measures)
BED_PROPERTIES = {"density": ("bed_density", "kg/m3"),
                  "specific_heat": ("specific_heat", "J/kg/K")}


@dataclass(frozen=True)
class PropertySource:
    """Where a layer's conductivity, density and specific heat come from when its case names
    them rather than giving numbers: ``kind`` "gas" (``name`` "air": CoolProp at
    ``temperature`` [K] and ``pressure`` [Pa], :mod:`granheat.materials.air`) or "material"
    (a granheat material at ``temperature`` [K], :func:`granheat.materials.material`,
    ``extrapolate`` beyond its table)."""

    kind: str
    name: str
    temperature: float
    pressure: float | None = None
    extrapolate: bool = False

    def __post_init__(self):
        if self.kind not in ("gas", "material"):
            raise ConfigError(f"property source: kind must be 'gas' or 'material', "
                              f"got {self.kind!r}")
        if self.kind == "gas" and (self.name != "air" or self.pressure is None):
            raise ConfigError("property source: the gas is 'air', at a pressure")

    def value(self, prop: str) -> float | None:
        """Property ``prop`` (a key of :data:`LAYER_PROPERTIES`, or ``bed_density`` of a
        material) in SI, or None where the material has no such property (the case then
        gives it)."""
        if self.kind == "gas":
            from granheat.materials import air

            gas = {"conductivity": air.conductivity, "density": air.density,
                   "specific_heat": air.specific_heat}
            return gas[prop](self.temperature, self.pressure)
        from granheat.materials import material

        mat = material(self.name)
        return (mat.value(prop, self.temperature, extrapolate=self.extrapolate)
                if mat.has(prop) else None)

    def to_dict(self) -> dict:
        """The case-file keys that name this source (SI numbers)."""
        if self.kind == "gas":
            return {"gas": self.name, "temperature": self.temperature,
                    "pressure": self.pressure}
        return {"material": self.name, "temperature": self.temperature,
                **({"extrapolate": True} if self.extrapolate else {})}


@dataclass(frozen=True)
class Layer(_ThermalBody):
    """A solid (or stagnant) layer of the stack.

    Parameters
    ----------
    name : str
        The layer's name (the fit's paths name it: ``layers.<name>.<field>``).
    thickness : float
        Thickness [m].
    conductivity : float
        Thermal conductivity [W/m/K].
    density : float
        Density [kg/m3].
    specific_heat : float
        Specific heat [J/kg/K].
    velocity : float, optional
        Velocity along x [m/s]; 0 for a stagnant layer.
    properties_from : PropertySource, optional
        The gas or material at a temperature the properties were taken from (None: given
        as numbers); a property that differs from it (a fitted conductivity, say) is the
        layer's own.
    """

    name: str
    thickness: float
    conductivity: float
    density: float
    specific_heat: float
    velocity: float = 0.0
    properties_from: PropertySource | None = None


@dataclass(frozen=True)
class Bed(_ThermalBody):
    """The particle bed as a continuum (Eq. S5).

    Parameters
    ----------
    conductivity : float
        Effective conductivity k_eff [W/m/K].
    density : float
        Bed density [kg/m3].
    specific_heat : float
        Specific heat [J/kg/K].
    depth : float
        Channel depth [m].
    velocity : float, optional
        Plug-flow velocity U along x [m/s].
    back : str, optional
        The condition at its back face, one of :data:`~granheat.mpr.case.BACK_BOUNDARIES`.
    properties_from : PropertySource, optional
        The particle material at a temperature that the density and specific heat were
        taken from (:data:`~granheat.mpr.case.BED_PROPERTIES`; None: given as numbers).

    Raises
    ------
    ConfigError
        If ``properties_from`` names a gas.
    """

    conductivity: float
    density: float
    specific_heat: float
    depth: float
    velocity: float = 0.0
    back: str = "adiabatic"
    properties_from: PropertySource | None = None

    def __post_init__(self):
        if self.properties_from is not None and self.properties_from.kind != "material":
            raise ConfigError("bed: its properties come from a material, not a gas")


@dataclass(frozen=True)
class Source:
    """The modulated laser.

    Parameters
    ----------
    heat_flux : float
        Absorbed heat-flux amplitude q0 [W/m2] (the peak value for a Gaussian).
    beam_width : float, optional
        Extent along the flow [m]; inf makes the model 1D.
    beam_length : float, optional
        Extent across the flow [m]; None is infinite (the paper's 2D strip).
    shape : str, optional
        "uniform" (top hat) or "gaussian" (width and length are then 1/e^2 diameters).
    """

    heat_flux: float
    beam_width: float = 0.020
    beam_length: float | None = None
    shape: str = "uniform"


@dataclass(frozen=True)
class Surface:
    """Losses from the heated surface.

    Parameters
    ----------
    emissivity : float, optional
        Emissivity of the surface [-].
    temperature : float, optional
        Mean surface temperature [K] about which the radiation loss is linearised.
    convection : float, optional
        Convective coefficient [W/m2/K].
    """

    emissivity: float = 0.9
    temperature: float = 573.15
    convection: float = 0.0

    @property
    def loss_coefficient(self) -> float:
        """h = 4 eps sigma T^3 + h_conv [W/m2/K] (radiation linearised about T)."""
        return 4.0 * self.emissivity * STEFAN_BOLTZMANN * self.temperature**3 + self.convection


@dataclass(frozen=True)
class Detector:
    """Where the surface temperature is read.

    Parameters
    ----------
    position : float, optional
        Distance from the beam centre along x [m].
    width : float, optional
        Width of the spot it averages over [m]; 0 is a point, in 3D the spot is a square.
    """

    position: float = 0.0
    width: float = 0.0


@dataclass(frozen=True)
class Case:
    """A complete MPR forward problem.

    Parameters
    ----------
    source : Source
        The modulated laser.
    surface : Surface
        The losses from the heated surface.
    layers : tuple of Layer
        The layers, from the heated surface inwards.
    bed : Bed
        The bed behind the layers.
    detector : Detector, optional
        Where the surface temperature is read.
    frequencies : tuple of float, optional
        Modulation frequencies of the sweep [Hz].
    uncertainty : tuple of (str, float or str), optional
        Standard uncertainties of inputs as (dotted path, u) pairs, u an SI number or a
        percentage string ("2%"): ``mpr calibrate`` writes q0's there, and the fit's
        uncertainty budget reads them (:func:`granheat.mpr.fit.case_budget`).
    """

    source: Source
    surface: Surface
    layers: tuple[Layer, ...]
    bed: Bed
    detector: Detector = field(default_factory=Detector)
    frequencies: tuple[float, ...] = (0.03, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0)
    uncertainty: tuple[tuple[str, float | str], ...] = ()

    @property
    def uncertainties(self) -> dict:
        """{dotted path: standard uncertainty (SI number or "2%")}."""
        return dict(self.uncertainty)

    def layer(self, name: str) -> Layer:
        """The layer named ``name``.

        Parameters
        ----------
        name : str
            The layer's name.

        Returns
        -------
        Layer
            The layer.

        Raises
        ------
        ConfigError
            If the case has no layer of that name.
        """
        for lay in self.layers:
            if lay.name == name:
                return lay
        raise ConfigError(f"case has no layer named {name!r} "
                          f"(layers: {', '.join(x.name for x in self.layers)})")

    def with_layer(self, name: str, **changes) -> "Case":
        """A copy with the named layer's fields replaced.

        Parameters
        ----------
        name : str
            The layer's name.
        **changes
            New values of the layer's fields [SI].

        Returns
        -------
        Case
            The changed copy.
        """
        self.layer(name)
        layers = tuple(replace(x, **changes) if x.name == name else x for x in self.layers)
        return replace(self, layers=layers)


# --------------------------------------------------------------------------- validation

def validate(case: Case, where: str = "case") -> Case:
    """Check physical ranges; raise :class:`~granheat.errors.ConfigError` naming the offending
    field."""
    def positive(value, what):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ConfigError(f"{where}: {what} must be a positive finite number, got {value!r}")

    positive(case.source.heat_flux, "source.heat_flux")
    if not (case.source.beam_width > 0):
        raise ConfigError(f"{where}: source.beam_width must be positive (inf for 1D)")
    if case.source.beam_length is not None:
        positive(case.source.beam_length, "source.beam_length")
    if case.source.shape not in BEAM_SHAPES:
        raise ConfigError(f"{where}: source.shape must be one of {BEAM_SHAPES}")
    if not (0.0 <= case.surface.emissivity <= 1.0):
        raise ConfigError(f"{where}: surface.emissivity must be in [0, 1]")
    positive(case.surface.temperature, "surface.temperature")
    if not (math.isfinite(case.surface.convection) and case.surface.convection >= 0):
        raise ConfigError(f"{where}: surface.convection must be >= 0")
    names = [lay.name for lay in case.layers]
    if len(set(names)) != len(names):
        raise ConfigError(f"{where}: layer names must be unique, got {names}")
    for lay in case.layers:
        for attr in ("thickness", "conductivity", "density", "specific_heat"):
            positive(getattr(lay, attr), f"layers.{lay.name}.{attr}")
        if not math.isfinite(lay.velocity):
            raise ConfigError(f"{where}: layers.{lay.name}.velocity must be finite")
    for attr in ("conductivity", "density", "specific_heat"):
        positive(getattr(case.bed, attr), f"bed.{attr}")
    if case.bed.back not in BACK_BOUNDARIES:
        raise ConfigError(f"{where}: bed.back must be one of {BACK_BOUNDARIES}")
    if case.bed.back != "semi-infinite":
        positive(case.bed.depth, "bed.depth")
    if not math.isfinite(case.bed.velocity):
        raise ConfigError(f"{where}: bed.velocity must be finite")
    if not (math.isfinite(case.detector.position) and math.isfinite(case.detector.width)
            and case.detector.width >= 0):
        raise ConfigError(f"{where}: detector.position must be finite and width >= 0")
    if not case.frequencies:
        raise ConfigError(f"{where}: sweep.frequencies must not be empty")
    for f in case.frequencies:
        positive(f, "sweep.frequencies")
    return case


# --------------------------------------------------------------------------- TOML

def _read_layer(t: Table) -> Layer:
    name = t.string("name")
    thickness = t.quantity("thickness", "m", positive=True)
    velocity = t.quantity("velocity", "m/s", 0.0)
    source = None
    if t.has("material"):
        source = PropertySource("material", t.string("material"),
                                t.quantity("temperature", "K", positive=True),
                                extrapolate=t.boolean("extrapolate", False))
    elif t.has("gas"):
        from granheat.materials import air

        source = PropertySource("gas", t.choice("gas", ("air",)),
                                t.quantity("temperature", "K", positive=True),
                                pressure=t.quantity("pressure", "Pa", air.ATMOSPHERE,
                                                    positive=True, bound=PRESSURE))
    values = {}
    for prop, unit in LAYER_PROPERTIES.items():
        derived = None if source is None or t.has(prop) else source.value(prop)
        values[prop] = t.quantity(prop, unit, positive=True) if derived is None else derived
    t.finish()
    return Layer(name, thickness, values["conductivity"], values["density"],
                 values["specific_heat"], velocity, source)


def case_from_table(top: Table) -> Case:
    """Build a :class:`Case` from a parsed case file (see docs/mpr.md for the keys)."""
    s = top.table("source")
    source = Source(
        heat_flux=s.quantity("heat_flux", "W/m**2", positive=True),
        beam_width=s.quantity("beam_width", "m", math.inf, positive=True),
        beam_length=s.quantity("beam_length", "m", None, positive=True),
        shape=s.choice("shape", BEAM_SHAPES, "uniform"),
    )
    s.finish()
    su = top.table("surface", {})
    surface = Surface(
        emissivity=su.quantity("emissivity", "dimensionless", 0.9, nonnegative=True, maximum=1),
        temperature=su.quantity("temperature", "K", 573.15, positive=True),
        convection=su.quantity("convection", "W/m**2/K", 0.0, nonnegative=True),
    )
    su.finish()
    layers = tuple(_read_layer(t) for t in top.tables("layers", []))
    b = top.table("bed")
    back = b.choice("back", BACK_BOUNDARIES, "adiabatic")
    if back == "semi-infinite":
        depth = b.quantity("depth", "m", math.inf, positive=True)
    else:
        depth = b.quantity("depth", "m", positive=True)
    particles = None
    if b.has("material"):
        particles = PropertySource("material", b.string("material"),
                                   b.quantity("temperature", "K", positive=True),
                                   extrapolate=b.boolean("extrapolate", False))
    values = {}
    for name, (prop, unit) in BED_PROPERTIES.items():
        derived = None if particles is None or b.has(name) else particles.value(prop)
        values[name] = b.quantity(name, unit, positive=True) if derived is None else derived
    bed = Bed(
        conductivity=b.quantity("conductivity", "W/m/K", positive=True),
        depth=depth,
        velocity=b.quantity("velocity", "m/s", 0.0),
        back=back,
        properties_from=particles,
        **values,
    )
    b.finish()
    d = top.table("detector", {})
    detector = Detector(position=d.quantity("position", "m", 0.0),
                        width=d.quantity("width", "m", 0.0, nonnegative=True))
    d.finish()
    sw = top.table("sweep", {})
    freqs = sw.quantities("frequencies", "Hz", list(Case.frequencies), positive=True)
    sw.finish()
    case = validate(Case(source, surface, layers, bed, detector, tuple(freqs)), top.source)
    uncertainty = _read_uncertainty(top.table("uncertainty", {}), case)
    top.finish()
    return replace(case, uncertainty=uncertainty)


def _read_uncertainty(t: Table, case: Case) -> tuple:
    """The ``[uncertainty]`` table: {"dotted.path" = u}, u a percentage ("2%") or a quantity
    in the field's unit (a number is SI), for numeric fields of ``case``."""
    from granheat.mpr.fit import get_value, parse_uncertainty, si_unit

    out = []
    for path, raw in t.data.items():
        where = t.where(f'"{path}"')
        try:
            value = get_value(case, path)
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from None
        if isinstance(raw, str) and raw.strip().endswith("%"):
            parse_uncertainty(t.string(path), value, where)
            out.append((path, raw.strip()))
        else:
            out.append((path, t.quantity(path, si_unit(path), nonnegative=True)))
    t.finish()
    return tuple(out)


def read_case(path) -> Case:
    """Read a case TOML file into a :class:`Case` (the keys are in docs/mpr.md).

    Parameters
    ----------
    path : str or path-like
        The case file.

    Returns
    -------
    Case
        The validated case.

    Raises
    ------
    ConfigError
        If the file is not a valid case, naming the file and key.
    """
    return case_from_table(Table(load_toml(path), str(path)))


def _layer_dict(layer: Layer, keep_derived: bool) -> dict:
    """A layer's case-file keys; without ``keep_derived``, the properties its gas or material
    gives at its temperature are left out (the reader derives them)."""
    out = {"name": layer.name, "thickness": layer.thickness}
    source = layer.properties_from
    if source is not None:
        out.update(source.to_dict())
    for prop in LAYER_PROPERTIES:
        value = getattr(layer, prop)
        if keep_derived or source is None or source.value(prop) != value:
            out[prop] = value
    out["velocity"] = layer.velocity
    return out


def case_to_dict(case: Case, *, keep_derived: bool = True) -> dict:
    """The case as a TOML-ready dict in SI, inverse of :func:`case_from_table`. A layer or
    bed whose properties come from a gas or material (:class:`PropertySource`) names it and
    its temperature; ``keep_derived`` writes the property values too (a record of the numbers
    used, as ``result.json`` holds: the reader takes them as given), without it only the
    values that differ from the source's (so that editing the temperature changes them)."""
    src = {"heat_flux": case.source.heat_flux, "shape": case.source.shape}
    if math.isfinite(case.source.beam_width):
        src["beam_width"] = case.source.beam_width
    if case.source.beam_length is not None:
        src["beam_length"] = case.source.beam_length
    bed = {"conductivity": case.bed.conductivity}
    source = case.bed.properties_from
    if source is not None:
        bed.update(source.to_dict())
    for name, (prop, _) in BED_PROPERTIES.items():
        value = getattr(case.bed, name)
        if keep_derived or source is None or source.value(prop) != value:
            bed[name] = value
    bed.update(velocity=case.bed.velocity, back=case.bed.back)
    if math.isfinite(case.bed.depth):
        bed["depth"] = case.bed.depth
    return {
        "source": src,
        "surface": {"emissivity": case.surface.emissivity,
                    "temperature": case.surface.temperature,
                    "convection": case.surface.convection},
        "layers": [_layer_dict(x, keep_derived) for x in case.layers],
        "bed": bed,
        "detector": {"position": case.detector.position, "width": case.detector.width},
        "sweep": {"frequencies": list(case.frequencies)},
        **({"uncertainty": dict(case.uncertainty)} if case.uncertainty else {}),
    }


def case_to_toml(case: Case, header: str = "") -> str:
    """TOML text of a case to edit, with a comment header and the units of each key.

    A layer or bed of a named gas or material gets its name and temperature, and its
    properties only where they differ from what the reader derives from those
    (:func:`~granheat.mpr.case.case_to_dict` without ``keep_derived``).

    Parameters
    ----------
    case : Case
        The case.
    header : str, optional
        Text of the comment at the top, one ``#`` line per line.

    Returns
    -------
    str
        TOML text that :func:`read_case` reads back into ``case``.
    """
    import tomli_w

    comment = "".join(f"# {line}\n" for line in header.splitlines())
    units = ("# Units (SI): heat_flux W/m2, lengths m, conductivity W/m/K, density kg/m3,\n"
             "# specific_heat J/kg/K, velocity m/s, temperature K, convection W/m2/K, "
             "frequencies Hz.\n# Strings with units are accepted too: \"10 um\", \"300 degC\".\n"
             "# [uncertainty]: standard uncertainties of inputs (SI or \"2%\"), read by "
             "the fit's budget.\n# A layer or bed that names a gas or material takes its "
             "properties at its temperature;\n# to move the case to another temperature, "
             "change each of them, [surface]'s and k_eff.\n")
    return comment + units + tomli_w.dumps(case_to_dict(case, keep_derived=False))
