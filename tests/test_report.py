"""Markdown + PNG reports (runtime/report/)."""
import re

import pytest

from flexsym.runtime.errors import ConfigError
from flexsym.runtime import report
from flexsym.runtime.report import write_report


def assert_tables_render(md: str):
    """Every pipe table of the Markdown renders in CommonMark + GFM tables (markdown-it-py):
    as many tables as the source has, and every source row has exactly the header's cells (a
    bare | in a cell would split it, and GFM silently drops the excess cells)."""
    from markdown_it import MarkdownIt
    tokens = MarkdownIt("commonmark").enable("table").parse(md)
    rendered = sum(1 for t in tokens if t.type == "table_open")
    lines = md.splitlines()
    tables = 0
    for k in range(1, len(lines)):
        if re.fullmatch(r"\|(-+\|)+", lines[k].replace(":", "")) and lines[k - 1].startswith("|"):
            tables += 1
            width = lambda row: len(re.split(r"(?<!\\)\|", row.strip())) - 2   # noqa: E731
            n = width(lines[k - 1])
            j = k + 1
            while j < len(lines) and lines[j].startswith("|"):
                assert width(lines[j]) == n, f"table {tables}, row {lines[j][:60]!r}: " \
                    f"{width(lines[j])} cells, header {n}"
                j += 1
    assert rendered == tables > 0


def test_table_check_catches_a_bare_bar():
    good = "| a | b |\n|---|---|\n| 1 | 2 |\n"
    assert_tables_render(good)
    bad = "| a | \\|x\\| |\n|---|---|\n| 1 | |2| |\n"
    with pytest.raises(AssertionError):
        assert_tables_render(bad)


@pytest.fixture(scope="module")
def driveline_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("rep_driveline")
    path = write_report("rotor_shaft_hub_beam", out, progress=lambda msg: None)
    return out, path.read_text()


def test_driveline_report_sections_and_plots(driveline_report):
    out, md = driveline_report
    assert_tables_render(md)
    for heading in ("## 1. Table 2", "## 2. Table 1", "## 3. Eigenvalues vs R_a and R_b",
                    "## 4. FEM cross-check", "## 5. Mode shapes"):
        assert heading in md
    assert "Section failed" not in md and "Traceback" not in md
    pngs = re.findall(r"!\[[^\]]*\]\(([^)]+\.png)\)", md)
    assert {"table1_lumped.png", "sweep_R_a.png", "sweep_R_b.png", "mode_shapes.png"} <= set(pngs)
    for png in pngs:
        assert (out / png).stat().st_size > 1000
    assert len(list(out.glob("sweep_*.csv"))) == 8
    assert md.count("verify_root_count(roots, p, elements=40)`: []") == 2


def test_driveline_report_numbers(driveline_report):
    """The report computes these; the published values appear only here, as expectations."""
    _, md = driveline_report
    t2 = md.split("## 1.")[1].split("## 2.")[0]
    rows = [r.split("|")[1:-1] for r in t2.splitlines() if re.match(r"\| [1-6] \|", r)]
    lam = [float(r[1]) for r in rows]
    assert lam == pytest.approx([0.0278, 0.4148, 0.5866, 0.7185, 0.8296, 0.9276], abs=6e-5)
    assert [float(r[3]) for r in rows] == pytest.approx(
        [0.0141, 3.1417, 6.2832, 9.4248, 12.5664, 15.7080], abs=2e-4)
    assert "√β = √(R_b / (3 R_c)) = 18.2574" in t2
    t1 = md.split("## 2.")[1].split("## 3.")[0]
    got = {float(r.split("|")[1]): (float(r.split("|")[2]), float(r.split("|")[3]))
           for r in t1.splitlines() if re.match(r"\| [0-9.]+ \| [0-9]", r)}
    for mu, exact1, lumped in ((0.1, 1.632, 1.049), (1, 2.029, 1.414), (25, 3.021, 5.099)):
        assert got[mu] == pytest.approx((exact1, lumped), abs=6e-4)


def test_unknown_config_raises_config_error(tmp_path):
    with pytest.raises(ConfigError, match="unknown configuration"):
        write_report("no_such_configuration", tmp_path, progress=lambda msg: None)


def test_failing_section_still_writes_report(tmp_path, monkeypatch):
    def ok(c):
        return "## fine\n\nall good\n"

    def bad(c):
        raise ValueError("boom\nsecond line")

    monkeypatch.setattr(report, "report_families", lambda: {
        "craig1990": ([("ok", ok), ("bad", bad)], lambda *a: object())})
    with pytest.raises(RuntimeError, match=r"report: 1 section\(s\) failed: bad"):
        write_report("hub_beam", tmp_path, progress=lambda msg: None)
    md = (tmp_path / "report.md").read_text()
    assert "all good" in md
    assert "**Section failed:** `ValueError: boom`" in md
    assert "Traceback" not in md and "second line" not in md


def test_hub_beam_report(tmp_path, monkeypatch):
    from flexsym.runtime.report import craig1990, craig1990_rig
    # the rig sections (open-loop runs, tuning: ~40 s) are checked by the slow test below
    monkeypatch.setattr(craig1990, "SECTIONS", [s for s in craig1990.SECTIONS
                                                if s not in craig1990_rig.SECTIONS])
    path = write_report("hub_beam", tmp_path, progress=lambda msg: None)
    text = path.read_text()
    for heading in ("## 1.", "## 2.", "## 3.", "## 4.", "## 5.", "## 6.", "## 7.", "## 8."):
        assert heading in text
    assert "Section failed" not in text
    assert_tables_render(text)
    assert "fall *below* the exact" in text          # Appendix C, explained
    assert "below exact" in text                     # Appendix B, the printed convention
    for png in ("convergence.png", "step.png", "bode.png", "fundamental_vs_R.png",
                "fundamental_vs_J.png"):
        assert (tmp_path / png).stat().st_size > 5000, png


@pytest.mark.slow
def test_satellite_report(tmp_path):
    """The configuration declares its family; Table 1 to 3e-5, zeros equal for both masses,
    the gain table's damping-target tune finds the formula's k₁, every method agrees."""
    import re
    from flexsym.runtime.report import write_report
    path = write_report("satellite_pma", str(tmp_path), progress=lambda *_: None)
    text = path.read_text()
    for png in ("pole_zero", "root_locus", "maneuver_1", "maneuver_2", "maneuver_3"):
        assert (tmp_path / f"{png}.png").stat().st_size > 10_000
    worst = float(re.search(r"Largest relative difference from the legible entries: (\S+) ",
                            text).group(1))
    assert worst < 3e-5
    assert "Largest relative difference between the two masses: 0" in text
    assert_tables_render(text)
    rows = [r for r in text.splitlines() if re.match(r"\| [2-7] \| [1-6] \|", r)]
    assert len(rows) == 6
    for r in rows:
        cells = [x.strip() for x in r.strip("|").split("|")]
        assert float(cells[5]) == pytest.approx(float(cells[2]), rel=0.01)   # ζ-target ≈ formula
        assert cells[-1] == "yes"


@pytest.mark.slow
def test_hub_beam_rig_report_sections(tmp_path, monkeypatch):
    from flexsym.runtime.report import craig1990, craig1990_rig
    monkeypatch.setattr(craig1990, "SECTIONS", craig1990_rig.SECTIONS)
    text = write_report("hub_beam", tmp_path, progress=lambda msg: None).read_text()
    for heading in ("## 9.", "## 10.", "## 11.", "## 12.", "## 13."):
        assert heading in text
    assert "Section failed" not in text and "requirements met" in text
    assert "| 1 | 2.28113 | 53.407" in text               # the rig's 8.5 Hz fundamental
    for png in ("openloop_sine.png", "openloop_triangle.png", "friction_convergence.png",
                "reduced_bode.png", "reduced_error.png", "rig_slew.png"):
        assert (tmp_path / png).stat().st_size > 5000, png


def test_driveline_report_renders_to_html(driveline_report):
    """report.html: every Markdown table a <table>, every figure by its relative path."""
    from flexsym.runtime.report.html import write_html
    out, md = driveline_report
    page = write_html(out / "report.md").read_text()
    assert page.startswith("<!DOCTYPE html>") and "<h1>" in page
    tables = len(re.findall(r"^\|(?:-+\|)+$", md, flags=re.M))
    assert page.count("<table>") == tables > 0
    srcs = re.findall(r'<img src="([^"]+)"', page)
    assert srcs and all(not s.startswith("/") and (out / s).is_file() for s in srcs)


def test_report_cli_html(tmp_path, monkeypatch, capsys):
    from flexsym.runtime import cli

    def section(c):
        return "## t\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n![f](f.png)\n"
    monkeypatch.setattr(report, "report_families", lambda: {
        "craig1990": ([("t", section)], lambda *a: object())})
    assert cli.main(["report", "hub_beam", "--out", str(tmp_path / "r"), "--html"]) == 0
    page = (tmp_path / "r" / "report.html").read_text()
    assert "<table>" in page and "<td>1</td>" in page and '<img src="f.png"' in page
    assert (tmp_path / "r" / "report.md").is_file()


@pytest.mark.slow
def test_arm_report_every_section_and_table(tmp_path):
    """The hu_ulsoy1994 report: every section written, every table renders, Jₙ decreasing
    wherever defined, the figures written."""
    text = write_report("constrained_arm", tmp_path, progress=lambda m: None).read_text()
    assert "Section failed" not in text
    assert_tables_render(text)
    assert "| no |" not in text.split("## 3.")[0]
    for png in ("convergence_index.png", "run.png", "energy_drift.png", "axial_force.png"):
        assert (tmp_path / png).stat().st_size > 10_000
