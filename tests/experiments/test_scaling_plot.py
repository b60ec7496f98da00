"""``smallsize bench plot``: the scaling figure from the benches' JSON, and its errors."""

from __future__ import annotations

import json

import cv2
import pytest

from experiments.cli import main
from experiments.scaling_plot import BenchDocs, PlotInputError, load_doc, scaling_figure

SIM = {"scaling": [{"robots": n, "rtf": 90.0 / n ** 0.5, "pymunk_alone_rtf": 900.0 / n ** 0.4,
                    "ratio": 0.1} for n in (1, 2, 6, 12, 22)]}
STUDY = {"matches": 8, "duration_s": 60.0, "local_jobs1_s": 100.0, "local_jobs2_s": 55.0,
         "ray_2cpu_s": 60.0}


def test_the_figure_has_four_panels_at_the_stated_size(tmp_path):
    out = tmp_path / "scaling.png"
    scaling_figure(BenchDocs(sim=SIM, study=STUDY), out, machine="test machine")
    image = cv2.imread(str(out))
    assert image.shape[:2] == (825, 1100)  # 10 × 7.5 in at 110 dpi
    # Panels with data draw coloured lines; the two without say so in black on white.
    assert (image != 255).any(axis=2).mean() > 0.02


def test_cli_writes_the_png_and_refuses_a_wrong_bench_or_nothing(tmp_path, capsys):
    sim = tmp_path / "sim.json"
    sim.write_text(json.dumps(SIM))
    study = tmp_path / "study.json"
    study.write_text(json.dumps(STUDY))
    out = tmp_path / "f.png"
    assert main(["bench", "plot", "--sim", str(sim), "--study", str(study),
                 "--out", str(out)]) == 0
    assert out.stat().st_size > 10_000
    before = out.read_bytes()
    assert main(["bench", "plot", "--sim", str(sim), "--out", str(out)]) == 2  # no --force
    assert out.read_bytes() == before
    assert main(["bench", "plot", "--vision", str(sim), "--out", str(tmp_path / "g.png")]) == 2
    assert "no 'series'" in capsys.readouterr().err
    assert main(["bench", "plot", "--out", str(tmp_path / "h.png")]) == 2
    assert not (tmp_path / "g.png").exists() and not (tmp_path / "h.png").exists()
    assert main(["bench", "plot", "--sim", str(sim), "--out", str(sim)]) == 2  # an input


def test_unreadable_json_is_one_error(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(PlotInputError, match=r"bad\.json"):
        load_doc(bad, "scaling")
