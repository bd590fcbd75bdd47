"""The model's constants as the FMU declares them: the start values of its parameters in
modelDescription.xml, the axle layout and the static axle load computed from them, and the codes of
the contact models. Nothing here repeats a number of model.md: it is all read from the FMU."""

import math
import os
import re
import shutil
import zipfile
from dataclasses import dataclass

from fmpy import read_model_description

# The codes of the FMU's Integer parameter `contact`, by name (checked against the XML on load:
# its description lists "1 two-way Hertz ..., 2 rigid, ...").
CONTACT = {"two-way Hertz": 1, "rigid": 2, "one-way Hertz": 3, "nonlinear Hertz": 4}
HERTZ, RIGID = CONTACT["two-way Hertz"], CONTACT["rigid"]
ONE_WAY, NONLINEAR = CONTACT["one-way Hertz"], CONTACT["nonlinear Hertz"]
XML = "modelDescription.xml"


def contact_codes(md):
    """The contact-law codes the description of the `contact` parameter declares: name -> code."""
    contact = next((v for v in md.modelVariables if v.name == "contact"), None)
    if contact is None:
        raise ValueError("the model description has no `contact` parameter")
    pairs = re.findall(r"(\d) ((?:two-way |one-way |nonlinear )?Hertz|rigid)", contact.description or "")
    return {name: int(code) for code, name in pairs}


@dataclass(frozen=True)
class Model:
    """Parameter start values of the FMU, by variable name (`model['vehicle.a']`)."""
    start: dict

    @classmethod
    def from_description(cls, md):
        declared = contact_codes(md)
        wrong = {n: c for n, c in CONTACT.items() if declared.get(n) != c}
        if wrong:
            raise ValueError(f"contact codes {wrong} disagree with the FMU's `contact` description {declared}")
        start = {v.name: float(v.start) for v in md.modelVariables
                 if v.causality == "parameter" and v.type in ("Real", "Integer")}
        return cls(start)

    @classmethod
    def load(cls, fmu, out):
        """From the FMU if it exists, else from the copy an earlier run left in `out`."""
        path = fmu if fmu and os.path.isfile(fmu) else os.path.join(out, XML)
        return cls.from_description(read_model_description(path))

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
