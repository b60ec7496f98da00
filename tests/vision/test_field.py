"""Tests for sim2d.field: preset sizes, walls, lines, containment, validation."""

from __future__ import annotations

import dataclasses

import pytest

from vision.field import Field, Segment


def _length(segment: Segment) -> float:
    (x1, y1), (x2, y2) = segment
    return float(((x2 - x1) ** 2 + (y2 - y1) ** 2) ** 0.5)


def test_lab_is_5_by_3_m_with_walls_at_the_edges() -> None:
    lab = Field.lab()
    assert (lab.length_m, lab.width_m) == (5.0, 3.0)
    assert lab.wall_half_length_m == 2.5
    assert lab.wall_half_width_m == 1.5
    assert not lab.has_goals
    assert not lab.has_defense_areas
    walls = lab.wall_segments()
    assert len(walls) == 4
    assert sorted(_length(s) for s in walls) == pytest.approx([3.0, 3.0, 5.0, 5.0])
    corners = {point for segment in walls for point in segment}
    assert corners == {(-2.5, -1.5), (2.5, -1.5), (2.5, 1.5), (-2.5, 1.5)}
    assert lab.line_segments() == ()
    assert lab.center_circle() is None
    assert 1 <= lab.team_count_max <= 3


def test_division_b_sizes_and_walls() -> None:
    field = Field.division_b()
    assert (field.length_m, field.width_m, field.boundary_width_m) == (9.0, 6.0, 0.3)
    assert (field.goal_width_m, field.goal_depth_m) == (1.0, 0.18)
    assert (field.defense_area_width_m, field.defense_area_depth_m) == (2.0, 1.0)
    assert field.center_circle_radius_m == 0.5
    assert field.line_width_m == 0.01
    assert field.team_count_max == 6
    assert field.wall_half_length_m == pytest.approx(4.8)
    assert field.wall_half_width_m == pytest.approx(3.3)

    walls = field.wall_segments()
    assert len(walls) == 4 + 2 * 3
    outer = walls[:4]
    assert sorted(_length(s) for s in outer) == pytest.approx([6.6, 6.6, 9.6, 9.6])
    right_back, right_side_a, right_side_b = walls[4:7]
    assert right_back == ((pytest.approx(4.68), -0.5), (pytest.approx(4.68), 0.5))
    assert _length(right_side_a) == pytest.approx(0.18)
    assert _length(right_side_b) == pytest.approx(0.18)
    assert {right_side_a[0], right_side_b[0]} == {(4.5, -0.5), (4.5, 0.5)}
    left_back = walls[7]
    assert left_back[0][0] == pytest.approx(-4.68)
    # Goals sit between the goal line and the outer wall.
    for segment in walls[4:]:
        for x, _ in segment:
            assert 4.5 <= abs(x) <= field.wall_half_length_m


def test_division_b_lines() -> None:
    field = Field.division_b()
    lines = field.line_segments()
    assert len(lines) == 6 + 2 * 3
    top, bottom, left_goal, right_goal, halfway, centre = lines[:6]
    assert top == ((-4.5, 3.0), (4.5, 3.0))
    assert bottom == ((-4.5, -3.0), (4.5, -3.0))
    assert left_goal == ((-4.5, -3.0), (-4.5, 3.0))
    assert right_goal == ((4.5, -3.0), (4.5, 3.0))
    assert halfway == ((0.0, -3.0), (0.0, 3.0))
    assert centre == ((-4.5, 0.0), (4.5, 0.0))
    left_stretch, left_side_a, left_side_b = lines[6:9]
    assert left_stretch == ((-3.5, -1.0), (-3.5, 1.0))
    assert _length(left_side_a) == pytest.approx(1.0)
    assert _length(left_side_b) == pytest.approx(1.0)
    assert lines[9] == ((3.5, -1.0), (3.5, 1.0))
    assert field.center_circle() == ((0.0, 0.0), 0.5)


def test_division_a_sizes() -> None:
    field = Field.division_a()
    assert (field.length_m, field.width_m, field.boundary_width_m) == (12.0, 9.0, 0.3)
    assert (field.goal_width_m, field.goal_depth_m) == (1.8, 0.18)
    assert (field.defense_area_width_m, field.defense_area_depth_m) == (3.6, 1.8)
    assert field.center_circle_radius_m == 0.5
    assert field.team_count_max == 11
    assert field.wall_half_length_m == pytest.approx(6.3)
    assert field.wall_half_width_m == pytest.approx(4.8)
    walls = field.wall_segments()
    assert len(walls) == 10
    assert walls[4] == ((pytest.approx(6.18), -0.9), (pytest.approx(6.18), 0.9))
    assert field.line_segments()[6] == ((-4.2, -1.8), (-4.2, 1.8))


def test_contains_and_playing_area() -> None:
    field = Field.division_b()
    assert field.contains(0.0, 0.0)
    assert field.contains(4.7, 3.2)
    assert field.contains(4.8, 3.3)
    assert not field.contains(4.81, 0.0)
    assert not field.contains(0.0, -3.31)
    assert field.contains(4.7, 0.0, margin_m=0.09)
    assert not field.contains(4.75, 0.0, margin_m=0.09)
    assert field.inside_playing_area(4.5, -3.0)
    assert not field.inside_playing_area(4.6, 0.0)
    lab = Field.lab()
    assert lab.contains(2.4, 1.4, margin_m=0.09)
    assert not lab.contains(2.45, 0.0, margin_m=0.09)
    assert lab.inside_playing_area(2.5, 1.5)


def test_field_is_frozen() -> None:
    field = Field.lab()
    with pytest.raises(dataclasses.FrozenInstanceError):
        field.length_m = 6.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("change", "name"),
    [
        ({"length_m": 0.0}, "length_m"),
        ({"width_m": -1.0}, "width_m"),
        ({"boundary_width_m": -0.1}, "boundary_width_m"),
        ({"goal_width_m": -1.0}, "goal_width_m"),
        ({"goal_depth_m": 0.0}, "goal_depth_m"),
        ({"goal_depth_m": 0.5}, "goal_depth_m"),
        ({"goal_width_m": 7.0}, "goal_width_m"),
        ({"defense_area_depth_m": 0.0}, "defense_area_depth_m"),
        ({"defense_area_width_m": 7.0}, "defense_area_width_m"),
        ({"center_circle_radius_m": 4.0}, "center_circle_radius_m"),
        ({"line_width_m": float("nan")}, "line_width_m"),
        ({"team_count_max": 0}, "team_count_max"),
        ({"name": ""}, "name"),
    ],
)
def test_validation_names_the_field(change: dict[str, object], name: str) -> None:
    with pytest.raises(ValueError, match=name):
        dataclasses.replace(Field.division_b(), **change)
