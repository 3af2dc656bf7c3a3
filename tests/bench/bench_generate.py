"""Benchmark: code generation of all methods (in memory) and the gcc build of the generated C.

    python bench/bench_generate.py [--quick]

Generation = flexsym.templates.codegen.generate(load_config("hub_beam")) (derivation + CasADi
module + C text, nothing written). Compile = gcc -O2 -fPIC -shared of the checked-in
generated/hub_beam/hub_beam_casadi.c + hub_beam_wrapper.c into a temporary directory.
--quick runs each once; otherwise generation once and the compile --repeat times (best).
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import flexsym
from flexsym.derive.config import load_config
from flexsym.templates.codegen import generate

GOAL_GENERATION_S = 30.0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="single compile run")
    ap.add_argument("--config", default="hub_beam")
    ap.add_argument("--repeat", type=int, default=3, help="compile repetitions (best of)")
    args = ap.parse_args()
    repeat = 1 if args.quick else args.repeat

    cfg = load_config(args.config)
    t0 = time.perf_counter()
    files = generate(cfg)
    t_gen = time.perf_counter() - t0
    c_bytes = sum(len(v) for k, v in files.items() if k.endswith(".c"))

    folder = Path(flexsym.__file__).resolve().parent / "generated" / args.config
    srcs = [folder / f"{args.config}_casadi.c", folder / f"{args.config}_wrapper.c"]
    cc = os.environ.get("CC", "gcc")
    if shutil.which(cc) is None:
        raise SystemExit("no C compiler found")
    times = []
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as tmp:
            cmd = [cc, "-O2", "-fPIC", "-shared", "-std=c99", "-I", str(folder),
                   "-o", str(Path(tmp) / f"lib{args.config}.so")] + [str(s) for s in srcs] + ["-lm"]
            t0 = time.perf_counter()
            res = subprocess.run(cmd, capture_output=True, text=True)
            times.append(time.perf_counter() - t0)
            if res.returncode != 0:
                raise SystemExit(f"gcc failed:\n{res.stderr}")
    src_bytes = sum(s.stat().st_size for s in srcs)

    print(f"config {args.config}: {len(files)} generated files, {c_bytes / 1e3:.0f} kB of C in memory")
    print(f"{'stage':<34}{'time [s]':>10}")
    print(f"{'generate() (all methods, memory)':<34}{t_gen:>10.2f}")
    print(f"{'gcc -O2 -fPIC -shared (best of ' + str(repeat) + ')':<34}{min(times):>10.2f}"
          f"   ({src_bytes / 1e3:.0f} kB source)")
    print(f"{'total':<34}{t_gen + min(times):>10.2f}")
    print(f"generation / goal ({GOAL_GENERATION_S:.0f} s) = {t_gen / GOAL_GENERATION_S:.2f}"
          f"  -> {'OK' if t_gen < GOAL_GENERATION_S else 'MISSED'}")


if __name__ == "__main__":
    main()
