#!/usr/bin/env python3
"""Times libigl beside `zweibein bench` on the same cube-sphere, in the same run.

libigl's classical pipeline on the mesh's triangles (each quad split in two, as
`igl.read_triangle_mesh` reads the OBJ): `gaussian_curvature` (the angle defect) and
`massmatrix(..., MASSMATRIX_TYPE_VORONOI)` (the mixed-Voronoi areas it is divided by) —
what zweibein's `angle-defect` method computes. Also its OBJ reader on the same file.
Medians of RUNS; then `zweibein bench` with both as peers, which prints the ratios.

    pip install libigl numpy
    python3 .ci/compare-libigl.py [--resolution 408] [--runs 5] [--zweibein target/release/zweibein]

Not part of CI (timings are never asserted); the README's speed table comes from it.
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time


def median_seconds(f, runs):
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--resolution", type=int, default=408, help="cube-sphere k (6 k² quads)")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--zweibein", default="target/release/zweibein")
    args = ap.parse_args()

    try:
        import igl
        import numpy as np
    except ImportError:
        sys.exit("libigl is not installed: pip install libigl numpy")

    with tempfile.TemporaryDirectory() as tmp:
        obj = os.path.join(tmp, "sphere.obj")
        subprocess.run(
            [args.zweibein, "generate", "sphere", "--resolution", str(args.resolution), "-o", obj],
            check=True,
            stdout=subprocess.DEVNULL,
        )
        holder = {}

        def read():
            holder["V"], holder["F"] = igl.read_triangle_mesh(obj)

        read_s = median_seconds(read, args.runs)
        V, F = holder["V"], holder["F"]

        def curvature():
            k = igl.gaussian_curvature(V, F)
            m = igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_VORONOI)
            return k / m.diagonal()

        curvature_s = median_seconds(curvature, args.runs)
        cores = os.cpu_count()
        try:
            from importlib.metadata import version

            igl_version = version("libigl")
        except Exception:
            igl_version = "?"
        print(
            f"libigl {igl_version} on {len(F)} triangles "
            f"({len(V)} vertices), {cores} cores, medians of {args.runs}: "
            f"read_triangle_mesh {read_s:.3f} s, gaussian_curvature + Voronoi massmatrix "
            f"{curvature_s:.3f} s",
            flush=True,
        )
        sys.exit(
            subprocess.run(
                [
                    args.zweibein,
                    "bench",
                    "--resolution",
                    str(args.resolution),
                    "--runs",
                    str(args.runs),
                    "--method",
                    "holonomy,holonomy-2,paper,angle-defect",
                    "--peer",
                    f"libigl angle defect + Voronoi mass={curvature_s}",
                    "--peer-load",
                    f"libigl read_triangle_mesh={read_s}",
                ]
            ).returncode
        )


if __name__ == "__main__":
    main()
