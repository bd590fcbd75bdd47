"""`make bench`, second part: simulated time / wall time of TrainTrack.fmu driven by fmpy.

The paper scenario (default experiment: 8 vehicles, 200 elements, dt = 1e-4 s, 10 s) with
1 ms communication steps, once recording a few outputs and once recording every output.
"""
import argparse
import time

from fmpy import read_model_description, simulate_fmu


def run(fmu, outputs, stop):
    start = time.perf_counter()
    simulate_fmu(fmu, stop_time=stop, output_interval=1e-3, output=outputs)
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--fmu", required=True)
    parser.add_argument("--stop", type=float, default=10.0)
    args = parser.parse_args()
    md = read_model_description(args.fmu)
    every = [v.name for v in md.modelVariables if v.causality == "output"]
    few = ["probe[1].w", "probe[1].a", "vehicle[1].body.a", "vehicle[1].wheelset[1].P"]
    for label, outputs in [(f"{len(few)} outputs", few), (f"all {len(every)} outputs", every)]:
        wall = run(args.fmu, outputs, args.stop)
        print(f"| simulated time / wall time through the FMU (fmpy, 1 ms steps, {label}) | "
              f"{args.stop / wall:.1f}x ({args.stop:.0f} s simulated in {wall:.2f} s) |")


if __name__ == "__main__":
    main()
