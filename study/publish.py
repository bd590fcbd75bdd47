"""Publishes a study run into the README: copies the figures to docs/figures/ and replaces the
block between `<!-- findings:begin -->` and `<!-- findings:end -->` of README.md with the run's
findings.md and the figures, so the README always shows what `make run` last produced.

Usage: publish.py --out DIR [--readme README.md] [--figures docs/figures]
"""
import argparse
import glob
import os
import re
import shutil

BEGIN, END = "<!-- findings:begin -->", "<!-- findings:end -->"


def publish(out, readme, figures):
    os.makedirs(figures, exist_ok=True)
    names = sorted(os.path.basename(p) for p in glob.glob(os.path.join(out, "fig*.png")))
    for name in names:
        shutil.copyfile(os.path.join(out, name), os.path.join(figures, name))
    with open(os.path.join(out, "findings.md")) as f:
        findings = f.read().strip()
    images = "\n".join(f"![{n[:-4]}]({figures}/{n})" for n in names)
    block = f"{BEGIN}\n{findings}\n\n{images}\n{END}"
    with open(readme) as f:
        text = f.read()
    if BEGIN not in text or END not in text:
        raise SystemExit(f"publish: {readme} has no {BEGIN} ... {END} block")
    text = re.sub(re.escape(BEGIN) + ".*?" + re.escape(END), lambda _: block, text, flags=re.S)
    with open(readme, "w") as f:
        f.write(text)
    print(f"[publish] {len(names)} figures to {figures}, findings into {readme}")


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--out", required=True)
    p.add_argument("--readme", default="README.md")
    p.add_argument("--figures", default="docs/figures")
    a = p.parse_args()
    publish(a.out, a.readme, a.figures)


if __name__ == "__main__":
    main()
