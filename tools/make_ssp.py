"""Packs examples/skyhook_ssp (SystemStructure.ssd and its .ssv parameter sets) with the built
TrainTrack.fmu and Skyhook.fmu into an SSP archive: python tools/make_ssp.py [out.ssp]."""

import pathlib
import sys
import zipfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
SOURCE = ROOT / "examples" / "skyhook_ssp"
FMUS = [ROOT / "target" / "fmu" / "TrainTrack.fmu", ROOT / "target" / "fmu" / "Skyhook.fmu"]


def make_ssp(out, fmus=FMUS):
    """Writes the archive to `out`; the FMUs go to resources/, where the .ssd's sources point."""
    out = pathlib.Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as ssp:
        ssp.write(SOURCE / "SystemStructure.ssd", "SystemStructure.ssd")
        for ssv in sorted(SOURCE.glob("*.ssv")):
            ssp.write(ssv, f"resources/{ssv.name}")
        for fmu in map(pathlib.Path, fmus):
            ssp.write(fmu, f"resources/{fmu.name}")
    return out


if __name__ == "__main__":
    print("wrote", make_ssp(sys.argv[1] if len(sys.argv) > 1 else ROOT / "target" / "ssp" / "Skyhook.ssp"))
