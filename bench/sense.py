"""Sensing speed: `mimic sense` images per second, the learned segmenter beside the colour baseline.

`python -m bench sense [--data=DIR] [--n=N]` senses N (default 20) 600x600 images of a scene data
set's test split (DIR, default data/scenes) with each detector, through `mimic.sense` as the
command runs it: PNG decode, detection, mask -> pose, naming. Without a data set it renders N
scenes first (`mimic dataset scenes`). Model loading is timed apart (once per process). Both
detectors see the same images in the same run. Target: >= 4 images/s learned.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
TARGET = 4.0  # images/s, learned


def images(data: Path, n: int) -> list[Path]:
    from perception.train_segmenter import read_manifest

    items = read_manifest(data)
    picked = [i.image for i in items if i.split == "test"] or [i.image for i in items]
    return picked[:n]


def main(argv: list[str]) -> int:
    n = 20
    data = REPO / "data" / "scenes"
    for arg in argv:
        if arg.startswith("--n="):
            n = int(arg.split("=", 1)[1])
        elif arg.startswith("--data="):
            data = Path(arg.split("=", 1)[1])
    from mimic.sense import make_sensor, sense
    from mimic.sense import read_image as _read  # noqa: F401 - imported outside the timings

    tmp = None
    if not (data / "manifest.json").is_file():
        tmp = tempfile.TemporaryDirectory()
        data = Path(tmp.name)
        subprocess.run(
            [
                sys.executable,
                "-m",
                "mimic",
                "dataset",
                "scenes",
                "--n",
                str(n),
                "--seed",
                "900",
                "-o",
                str(data),
            ],
            check=True,
            capture_output=True,
        )
    paths = images(data, n)
    rows = []
    for name in ("learned", "colour"):
        t0 = time.perf_counter()
        sensor = make_sensor(name)
        load = time.perf_counter() - t0
        sense(paths[0], sensor)  # warm-up: first-call allocations
        per, cpu0, found = [], time.process_time(), 0
        for path in paths:
            t = time.perf_counter()
            found += len(sense(path, sensor).objects)
            per.append(time.perf_counter() - t)
        cpu = (time.process_time() - cpu0) / len(paths)
        rows.append(
            (
                name,
                len(paths) / sum(per),
                statistics.median(per) * 1000,
                max(per) * 1000,
                cpu * 1000,
                load,
                found / len(paths),
            )
        )
    load_avg = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"sense benchmark: {len(paths)} images 600x600 from {data}, load average {load_avg:.1f}")
    print(
        f"{'detector':9} {'images/s':>8} {'ms med':>7} {'ms max':>7} {'CPU ms':>7} {'load s':>7}"
        f" {'objects':>7}"
    )
    for name, rate, med, mx, cpu, load, objs in rows:
        print(f"{name:9} {rate:>8.2f} {med:>7.1f} {mx:>7.1f} {cpu:>7.1f} {load:>7.2f} {objs:>7.1f}")
    learned = rows[0][1]
    print(
        f"\nlearned: {learned:.2f} images/s (target >= {TARGET:g}); baseline colour {rows[1][1]:.2f} images/s"
    )
    if tmp is not None:
        tmp.cleanup()
    return 0 if learned >= TARGET else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
