"""``sim render``'s scenes write every file (scripted scenes live in experiments)."""

import pytest

from experiments.scenes import render_scene


def test_render_scene_writes_all_files(tmp_path):
    result = render_scene("rotation", tmp_path, seconds=0.25, mp4=True)
    assert result.frames == 15
    for name in ("video.avi", "video.mp4", "calibration.yaml", "truth.csv"):
        assert (tmp_path / name).stat().st_size > 0
    with pytest.raises(ValueError, match="scene"):
        render_scene("nope", tmp_path)
