"""The model's constants as the FMU declares them: the start values of its parameters in
modelDescription.xml, the axle layout and the static axle load computed from them, and the code
tables of its coded Integer parameters. Nothing here repeats a number of model.md or a code of
variables.json: it is all read from the FMU."""

import math
import os
import shutil
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field

from fmpy import read_model_description

# The contact laws the studies name, as the FMU's code table for `contact` names them. The studies
# carry these names; the FMU's code for one comes from its modelDescription (Model.code).
HERTZ, RIGID = "two-way Hertz", "rigid"
ONE_WAY, NONLINEAR = "one-way Hertz", "nonlinear Hertz"
# The supports (track.support) and the wheel-flat depths (wheel.flat.kind), likewise by name.
CONTINUOUS, TWO_LAYER, THREE_LAYER = "continuous", "two layer", "three layer"
ROUNDED, FRESH = "rounded", "fresh"
# The endless track (track.extent) and the German high-interference profile (rail.psd).
ENDLESS, GERMAN_HIGH = "endless", "German high"
# The rails (track.rail).
EULER_BERNOULLI, TIMOSHENKO = "Euler-Bernoulli", "Timoshenko"
XML = "modelDescription.xml"


def code_tables(path):
    """variable -> {name: code}: every code table of the FMU (or its modelDescription.xml) at
    `path`, the tables build.rs generates from variables.json into the XML's vendor annotation
    (<Tool><codes>, under the tool name variables.json gives)."""
    xml = zipfile.ZipFile(path).read(XML) if zipfile.is_zipfile(path) else open(path, "rb").read()
    tables = ET.fromstring(xml).find("VendorAnnotations/Tool/codes")
    if tables is None:
        raise ValueError(f"{path} declares no code tables")
    return {table.get("name"): {code.get("name"): int(code.get("value")) for code in table} for table in tables}


def codes(path, variable):
    """The code table of an Integer parameter, name -> code, from the FMU (or its XML) at `path`."""
    table = code_tables(path).get(variable)
    if table is None:
        raise ValueError(f"{path} declares no code table for `{variable}`")
    return table


def code_of(tables, variable, name):
    """The code of `name` in the code table of `variable` among `tables` (code_tables), or a
    ValueError naming the declared names."""
    table = tables.get(variable, {})
    if name not in table:
        raise ValueError(f"the FMU declares no code `{name}` for `{variable}`: its codes are {table}")
    return table[name]


def coded(tables, values):
    """`values` (parameter -> value) with the name given for a coded parameter replaced by the
    FMU's code (tables: code_tables); numbers pass unchanged."""
    return {name: code_of(tables, name, value) if isinstance(value, str) and name in tables else value
            for name, value in values.items()}


@dataclass(frozen=True)
class Model:
    """Parameter start values of the FMU, by variable name (`model['vehicle.a']`), and its code
    tables (`model.code('contact', RIGID)`)."""
    start: dict
    codes: dict = field(default_factory=dict)    # variable -> {name: code}

    @classmethod
    def from_description(cls, md, codes=None):
        start = {v.name: float(v.start) for v in md.modelVariables
                 if v.causality == "parameter" and v.type in ("Real", "Integer")}
        return cls(start, codes or {})

    @classmethod
    def load(cls, fmu, out):
        """From the FMU if it exists, else from the copy an earlier run left in `out`."""
        path = fmu if fmu and os.path.isfile(fmu) else os.path.join(out, XML)
        model = cls.from_description(read_model_description(path), code_tables(path))
        for law in (HERTZ, RIGID, ONE_WAY, NONLINEAR):
            model.code("contact", law)
        return model

    def code(self, variable, name):
        """The FMU's code of `name` in the code table of `variable`."""
        return code_of(self.codes, variable, name)

    def names(self, variable):
        """code -> name of the code table of `variable`, in code order."""
        return {code: name for name, code in sorted(self.codes[variable].items(), key=lambda item: item[1])}

    def __getitem__(self, name):
        return self.start[name]

    @property
    def vehicle_length(self):
        return self["vehicle.length"]

    @property
    def axles(self):
        """Axle offsets behind the front of a vehicle, front to rear: the bogie centres sit at
        -+ a from the vehicle centre (length/2), the axles at -+ b from their bogie centre."""
        centre, a, b = self.vehicle_length / 2, self["vehicle.a"], self["vehicle.b"]
        return tuple(centre + s_a * a + s_b * b for s_a in (-1, 1) for s_b in (-1, 1))

    def axle_distances(self, vehicles):
        """d_j: distance of every axle of the train from the train front."""
        return [i * self.vehicle_length + d for i in range(vehicles) for d in self.axles]

    @property
    def axle_load(self):
        """Static axle load Q = g (Mc/4 + Mt/2 + Mw), N."""
        return self["g"] * (self["vehicle.Mc"] / 4 + self["vehicle.Mt"] / 2 + self["vehicle.Mw"])

    @property
    def beta(self):
        """Winkler beam wavenumber (k / 4EI)^(1/4), 1/m."""
        return (self["track.k"] / (4 * self["track.EI"])) ** 0.25

    @property
    def critical_speed(self):
        """(4 k EI / m^2)^(1/4), m/s."""
        return (4 * self["track.k"] * self["track.EI"] / self["track.m"] ** 2) ** 0.25

    def wheelset_on_rigid_ground(self, kH):
        """Frequency (Hz) and decay rate (1/s) of a wheelset on the Hertz spring over rigid ground,
        held by the primary suspension to a fixed bogie: sqrt((kH + k1)/Mw)/2pi and c1/(2 Mw)."""
        mw = self["vehicle.Mw"]
        return math.sqrt((kH + self["vehicle.k1"]) / mw) / (2 * math.pi), self["vehicle.c1"] / (2 * mw)


def keep_description(fmu, out):
    """Copy the FMU's modelDescription.xml into `out`, so that --from-csv works without the FMU."""
    with zipfile.ZipFile(fmu) as z, z.open(XML) as src, open(os.path.join(out, XML), "wb") as dst:
        shutil.copyfileobj(src, dst)
