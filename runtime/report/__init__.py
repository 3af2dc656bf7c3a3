"""Markdown + PNG reports, in families by source paper.

    from flexsym.runtime.report import write_report
    write_report("<config>", "/tmp/rep")   # sections from the configuration's `report`

A configuration names its family (``report = "craig1990"``); each family is a module here
with a context class and a list of sections, each section a function returning Markdown.
A failing section is noted in the markdown (one line), the report continues, and
``write_report`` raises RuntimeError at the end.
"""
from __future__ import annotations

import time
from pathlib import Path

import flexsym


def report_families() -> dict:
    """Report families by source paper: (sections, context). A configuration names its family
    with ``report = "..."`` (metadata.json ``report``)."""
    from . import axial, craig1990, hu_ulsoy1994, kural_ozkaya2001, proof_mass_actuator
    return {"axial": (axial.SECTIONS, axial.Context),
            "hu_ulsoy1994": (hu_ulsoy1994.SECTIONS, hu_ulsoy1994.Context),
            "craig1990": (craig1990.SECTIONS, craig1990.Context),
            "kural_ozkaya2001": (kural_ozkaya2001.SECTIONS, kural_ozkaya2001.Context),
            "proof_mass_actuator": (proof_mass_actuator.SECTIONS,
                                    proof_mass_actuator.Context)}


def _one_line(e: Exception) -> str:
    msg = str(e).strip().splitlines()
    return f"{type(e).__name__}: {msg[0]}" if msg else type(e).__name__


def write_report(config_name: str, out_dir: str, progress=print) -> Path:
    """Write ``out_dir/report.md`` and PNG plots; returns the report path.

    The sections are picked by configuration. A failing section is noted in the markdown (one
    line, no traceback), the report is still written, and then RuntimeError is raised.
    """
    from ..errors import ConfigError
    from .. import loader
    from ..model import locate
    family = loader.read_metadata(locate(config_name)).get("report")
    if family not in report_families():
        raise ConfigError(f"{config_name} declares no report (report = one of "
                          f"{', '.join(sorted(report_families()))})")
    sections, context = report_families()[family]
    t0 = time.time()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    progress(f"report: loading {config_name}")
    c = context(config_name, out, progress)
    parts = [f"# flexsym report: {config_name}\n\nAll values computed by flexsym "
             f"(flexsym {flexsym.__version__}).\n"]
    if getattr(context, "PREAMBLE", ""):
        parts.append(context.PREAMBLE + "\n")
    failed = []
    for title, fn in sections:
        ts = time.time()
        progress(f"report: {title} ...")
        try:
            parts.append(fn(c))
        except Exception as e:
            line = _one_line(e)
            failed.append(f"{title} ({line})")
            progress(f"report: {title} FAILED: {line}")
            parts.append(f"## {title}\n\n**Section failed:** `{line}`\n")
        progress(f"report: {title} done ({time.time() - ts:.1f} s)")
    if failed:
        parts.append(f"\n**{len(failed)} section(s) failed:** " + "; ".join(failed) + "\n")
    parts.append(f"\n---\nGenerated in {time.time() - t0:.1f} s.\n")
    path = out / "report.md"
    path.write_text("\n".join(parts))
    progress(f"report: wrote {path} ({time.time() - t0:.1f} s)")
    if failed:
        raise RuntimeError(f"report: {len(failed)} section(s) failed: " + "; ".join(failed))
    return path
