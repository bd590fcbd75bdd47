"""The command line the parallel studies share (track as built, where the track changes): where the
FMU is, where the output goes, quick or full, how many workers, and a rewrite of the report from the
last run's saved results without simulating.

    a = study_arguments(__doc__, RESULTS_PICKLE).parse_args()
    if rewritten_from_results(a, RESULTS_PICKLE, report.write, "[track changes]", "track_changes.md"):
        return 0
    ...
    save_and_write(a.out, RESULTS_PICKLE, (p, cfg, results), report.write, "[track changes]")"""

import argparse
import os
import pickle

from study.core.parallel import default_jobs
from study.core.progress import Heartbeat


def study_arguments(doc, results_pickle):
    """--fmu, --out, --quick, --jobs (default_jobs()) and --from-results; the description is the
    first line of the study's docstring."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--fmu", default="target/fmu/TrainTrack.fmu")
    ap.add_argument("--out", default="out")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--jobs", type=int, default=default_jobs(), help="worker processes (default 2)")
    ap.add_argument("--from-results", action="store_true",
                    help=f"do not simulate: rewrite the report and figures from DIR/{results_pickle}")
    return ap


def rewritten_from_results(a, results_pickle, write, tag, report_name):
    """With --from-results: the report rewritten from the saved (parameters, configuration, results)
    and True; otherwise False, with the output directory made."""
    os.makedirs(a.out, exist_ok=True)
    if not a.from_results:
        return False
    saved = os.path.join(a.out, results_pickle)
    with open(saved, "rb") as f:
        write(a.out, *pickle.load(f))
    print(f"{tag} {a.out}/{report_name} rewritten from {saved}")
    return True


def save_and_write(out, results_pickle, saved, write, tag):
    """The run's (parameters, configuration, results) saved for --from-results, then the report
    written from them under a heartbeat."""
    with open(os.path.join(out, results_pickle), "wb") as f:
        pickle.dump(saved, f)
    with Heartbeat(f"{tag} report", unit=None, start=f"{tag} writing the report and its figures"):
        write(out, *saved)
