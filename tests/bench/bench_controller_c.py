"""Controller step time: exported C (4-mode LQG on hub_beam, 10 observer states, 2 outputs)
against the Python/numpy step of the same realization, in the same run (goal: < 1 µs in C).

    python bench/bench_controller_c.py [--steps 10000000]

Also prints the Cortex-M4F code/data size of the controller object when arm-none-eabi-gcc is
installed (note: the M4F FPU is single precision; the exported code uses double).
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import flexsym
from flexsym.runtime import control as C
from flexsym.runtime.control import export as E

BENCH_C = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "PREFIX_controller.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv)
{
    long n = argc > 1 ? atol(argv[1]) : 10000000L, k;
    PREFIX_state s;
    PREFIX_real y[UPREFIX_NY] = {0};
    volatile double sink = 0.0;
    double t0, t1, best = 1e30;
    int rep;
    for (rep = 0; rep < 5; ++rep) {
        PREFIX_init(&s);
        t0 = now();
        for (k = 0; k < n; ++k) {
            PREFIX_real u;
            y[0] = (PREFIX_real)(1e-3 * (double)(k & 1023));
            u = PREFIX_step(&s, 0.5, y);
            sink += u;
            if ((k & 4095) == 0) {
                PREFIX_init(&s);     /* keep the (open-loop driven) state bounded */
            }
        }
        t1 = now();
        if ((t1 - t0) / (double)n < best) {
            best = (t1 - t0) / (double)n;
        }
    }
    printf("%.6e\n", best);
    return sink == 12345.0;
}
"""


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=10_000_000)
    a = ap.parse_args(argv)
    plant = C.make_plant(flexsym.load("hub_beam", "assumed_modes", 4), zeta=0.01)
    d = C.design("lqg", plant, {"u_max": 20.0})
    real = d.realize()
    cc = shutil.which("gcc") or shutil.which("cc")
    times, arm = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for prec, pre in (("double", "bq"), ("single", "bqs")):
            E.export(d, tmp, prefix=pre, plant=False, steps=50, precision=prec)
            src = Path(tmp) / f"bench_{pre}.c"
            src.write_text(BENCH_C.replace("UPREFIX", pre.upper()).replace("PREFIX", pre))
            for flags in (["-O2"], ["-O3", "-march=native"]):
                key = f"C {prec} {' '.join(flags)}"
                exe = Path(tmp) / (pre + "".join(flags).replace("=", "_"))
                subprocess.run([cc, "-std=c99", *flags, "-o", str(exe), str(src),
                                str(Path(tmp) / f"{pre}_controller.c"), "-lm"], check=True)
                out = subprocess.run([str(exe), str(a.steps)], capture_output=True, text=True)
                times[key] = float(out.stdout.split()[0])
                print(f"[bench] {key}: {times[key] * 1e9:.1f} ns/step", file=sys.stderr)
            if shutil.which("arm-none-eabi-gcc"):
                obj = Path(tmp) / f"{pre}_arm.o"
                subprocess.run(["arm-none-eabi-gcc", "-std=c99", "-mcpu=cortex-m4", "-mthumb",
                                "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16", "-O2", "-c", "-o",
                                str(obj), str(Path(tmp) / f"{pre}_controller.c")], check=True)
                line = subprocess.run(["arm-none-eabi-size", str(obj)], capture_output=True,
                                      text=True).stdout.splitlines()[1].split()
                und = subprocess.run(["arm-none-eabi-nm", "-u", str(obj)], capture_output=True,
                                     text=True).stdout.split()
                arm[prec] = (*(int(v) for v in line[:3]),
                             sorted({u for u in und if u.startswith("__aeabi")}))
    # Python baselines on the same realization
    rng = np.random.default_rng(0)
    ys = rng.normal(size=(20000, real.nw))
    for name, fn, n in (("numpy (vectorized)", real.step_fast, 20000),
                        ("python (C operation order)", real.step, 2000)):
        xc = real.init()
        t = time.perf_counter()
        for k in range(n):
            _, _, xc = fn(xc, ys[k])
            if k % 4096 == 0:
                xc = real.init()
        times[name] = (time.perf_counter() - t) / n
    c = times["C double -O2"]
    print(f"\n4-mode LQG controller step ({real.nx} states, {real.nw} inputs, saturation): "
          f"goal < 1 µs in C")
    print("| implementation | time per step | ratio to C double -O2 |")
    print("|---|---|---|")
    for k, v in times.items():
        print(f"| {k} | {v * 1e9:.1f} ns | {v / c:.2f}x |")
    print(f"\nC -O2 step {'meets' if c < 1e-6 else 'MISSES'} the 1 µs goal "
          f"({c * 1e9:.1f} ns).")
    for prec, (text, data, bss, soft) in arm.items():
        print(f"Cortex-M4F (-O2, hard float) {prec} controller object: text {text} B, data "
              f"{data} B, bss {bss} B (constants in .rodata, counted in text); soft-float "
              f"calls: {', '.join(soft) or 'none'}")


if __name__ == "__main__":
    main()
