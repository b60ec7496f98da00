"""The league's facts, in one home: field, goals, defense areas, ball, robots, teams.

What SSL-Vision's geometry packet carries (field size, lines, goals, penalty
areas, ball radius, max robot radius) plus the team names and sides. Every
other package imports these from here: the simulator builds its walls from
them, the camera renders their lines, vision rejects detections outside them,
the team AI and the referee play by them. Standard library only, so the team
AI can import it without pulling the simulator.

World frame (DESIGN.md §3): origin at the field centre, x along the field
length (towards the right goal), y along its width, z up; all lengths in
metres. The SSL protocol uses millimetres; convert at the edge.

Layout along +x from the centre (the −x side mirrors it)::

    0 ── halfway line
    L/2 − d_def ── defense-area stretch (parallel to the goal line)
    L/2 ── goal line (field line; goal mouth between y = ±w_goal/2)
    L/2 + d_goal ── inner face of the goal's back wall
    L/2 + b ── outer wall (b = boundary width, the margin between
               field lines and walls)

Field lines are described by their centre lines (of width ``line_width_m``),
walls by their inner faces (the surface a ball or robot touches).

Sides: blue defends the goal at −x and attacks +x, yellow the reverse
(:func:`attack_sign`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "BALL_MASS_KG",
    "BALL_RADIUS_M",
    "MAX_BALL_SPEED_MPS",
    "MAX_ROBOT_HEIGHT_M",
    "MAX_ROBOT_RADIUS_M",
    "TEAMS",
    "DefenseArea",
    "Field",
    "Goal",
    "Point",
    "Segment",
    "attack_sign",
    "other_team",
]

BALL_RADIUS_M = 0.0215
"""SSL ball radius (Ø 43 mm, rules §2.2), m; ball centres lie on the plane z = BALL_RADIUS_M."""

BALL_MASS_KG = 0.046
"""SSL ball mass (46 g, rules §2.2), kg."""

MAX_BALL_SPEED_MPS = 6.5
"""Largest legal ball speed after a kick (rules §8.3.7), m/s."""

MAX_ROBOT_RADIUS_M = 0.09
"""Largest robot radius the rules allow (Ø 0.18 m, rules §3.2.2 "Shape"), m; the geometry
packet's ``max_robot_radius``."""

MAX_ROBOT_HEIGHT_M = 0.15
"""Largest robot height the rules allow (rules §3.2.2 "Shape"), m."""

TEAMS: tuple[str, str] = ("blue", "yellow")
"""The two teams, by the colour of their centre dot."""


def other_team(team: str) -> str:
    """The opponent of ``team`` ("blue" ↔ "yellow")."""
    if team == "blue":
        return "yellow"
    if team == "yellow":
        return "blue"
    raise ValueError(f"team: must be one of {TEAMS}, got {team!r}")


def attack_sign(team: str) -> float:
    """+1 if ``team`` attacks the goal at +x (blue), −1 if it attacks −x (yellow)."""
    return 1.0 if team == "blue" else -1.0 if other_team(team) == "blue" else 0.0


@dataclass(frozen=True, slots=True)
class Goal:
    """One goal: the mouth on a goal line, and the box behind it (world frame, m).

    Attributes:
        team: the team that defends it ("blue": the goal at −x).
        center_x_m: x of the goal line's centre (±L/2).
        width_m: inner width of the mouth along y.
        depth_m: inner depth from the goal line to the back wall.
    """

    team: str
    center_x_m: float
    width_m: float
    depth_m: float

    @property
    def center(self) -> Point:
        """Centre of the goal line (m)."""
        return (self.center_x_m, 0.0)

    def contains(self, x_m: float, y_m: float) -> bool:
        """True if (x_m, y_m) lies past the goal line and within the mouth (|y| <= width/2)."""
        if abs(x_m) <= abs(self.center_x_m) or (x_m > 0.0) != (self.center_x_m > 0.0):
            return False
        return abs(y_m) <= 0.5 * self.width_m


@dataclass(frozen=True, slots=True)
class DefenseArea:
    """A team's defense (penalty) area: a rectangle on its goal line (world frame, m).

    Points are taken in the area's own coordinates ``u = L/2 + s·x`` (depth into
    the field from the goal line, ``s = attack_sign(team)``) and ``v = y``; the
    area is ``u_min_m <= u <= u_max_m``, ``|v| <= half_width_m`` (``u_min_m = 0``,
    ``u_max_m`` = depth for the area itself; :meth:`grown` moves all four sides).
    The rectangle is that of the lines' centres; rules measuring "lines
    included" grow it by half a line width.

    Attributes:
        team: the team whose goal it is in front of.
        half_length_m: L/2 of the field (the goal line's |x|).
        sign: ``attack_sign(team)``: +1 for blue (area at −x), −1 for yellow.
        u_min_m: near side, depth from the goal line (0, or −margin when grown).
        u_max_m: far side (the stretch parallel to the goal line), depth from the goal line.
        half_width_m: half the size along y.
    """

    team: str
    half_length_m: float
    sign: float
    u_min_m: float
    u_max_m: float
    half_width_m: float

    def local(self, x_m: float, y_m: float) -> tuple[float, float]:
        """(u, v): depth into the field from the goal line and y, m."""
        return self.half_length_m + self.sign * x_m, y_m

    def to_world(self, u_m: float, v_m: float) -> Point:
        """World point of area coordinates (u, v): ``x = (u − L/2)·s``, ``y = v``."""
        return (u_m - self.half_length_m) * self.sign, v_m

    def contains(self, x_m: float, y_m: float) -> bool:
        """True if (x_m, y_m) lies in the rectangle, its sides included."""
        u = self.half_length_m + self.sign * x_m
        return self.u_min_m <= u <= self.u_max_m and abs(y_m) <= self.half_width_m

    def distance(self, x_m: float, y_m: float) -> float:
        """Distance from (x_m, y_m) to the rectangle (0 inside), m."""
        u = self.half_length_m + self.sign * x_m
        du = max(self.u_min_m - u, 0.0, u - self.u_max_m)
        dy = max(abs(y_m) - self.half_width_m, 0.0)
        return math.hypot(du, dy)

    def nearest_local(self, u_m: float, v_m: float) -> tuple[float, float]:
        """The point of the rectangle nearest to area coordinates (u, v), in area coordinates, m."""
        return (min(max(u_m, self.u_min_m), self.u_max_m),
                min(max(v_m, -self.half_width_m), self.half_width_m))

    def nearest_point(self, x_m: float, y_m: float) -> Point:
        """The point of the rectangle nearest to (x_m, y_m) (itself when inside), m."""
        return self.to_world(*self.nearest_local(*self.local(x_m, y_m)))

    def grown(self, margin_m: float) -> DefenseArea:
        """The rectangle grown by ``margin_m`` on every side (negative shrinks it).

        ``grown(m).contains(p)`` is ``-m <= u <= depth + m and |y| <= w/2 + m``.
        """
        return DefenseArea(self.team, self.half_length_m, self.sign, self.u_min_m - margin_m,
                           self.u_max_m + margin_m, self.half_width_m + margin_m)

    def bounds(self) -> tuple[float, float, float, float]:
        """World box (x_lo, x_hi, y_lo, y_hi) of the rectangle, m."""
        xa = (self.u_min_m - self.half_length_m) * self.sign
        xb = (self.u_max_m - self.half_length_m) * self.sign
        return min(xa, xb), max(xa, xb), -self.half_width_m, self.half_width_m

Point = tuple[float, float]
"""A point (x_m, y_m) in the world frame (m)."""

Segment = tuple[Point, Point]
"""A straight segment between two world points (m)."""


@dataclass(frozen=True, slots=True)
class Field:
    """Geometry of a field or lab floor (world frame, metres).

    Attributes:
        name: short label ("lab", "division_b", ...).
        length_m: playing-area length along x (m), > 0.
        width_m: playing-area width along y (m), > 0.
        boundary_width_m: margin between the outer field lines and the walls (m), >= 0.
        goal_width_m: inner width of each goal mouth along y (m); 0 for no goals.
        goal_depth_m: inner depth of each goal along x, from the goal line to the
            back wall (m); 0 for no goals.
        goal_wall_thickness_m: thickness of the goal walls (m), >= 0 (for physics
            and rendering; the segments are the inner faces).
        defense_area_width_m: defense-area size along y (m); 0 for none.
        defense_area_depth_m: defense-area size along x, from the goal line into
            the field (m); 0 for none.
        center_circle_radius_m: centre-circle radius (m); 0 for none.
        line_width_m: width of the painted lines (m); 0 for an unmarked floor.
        team_count_max: largest number of robots one team may field.
    """

    name: str
    length_m: float
    width_m: float
    boundary_width_m: float
    goal_width_m: float
    goal_depth_m: float
    goal_wall_thickness_m: float
    defense_area_width_m: float
    defense_area_depth_m: float
    center_circle_radius_m: float
    line_width_m: float
    team_count_max: int

    def __post_init__(self) -> None:
        if not self.name:
            raise ValueError("name must be a non-empty string")
        for attr in ("length_m", "width_m"):
            value = getattr(self, attr)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{attr} must be finite and > 0, got {value!r}")
        for attr in (
            "boundary_width_m",
            "goal_width_m",
            "goal_depth_m",
            "goal_wall_thickness_m",
            "defense_area_width_m",
            "defense_area_depth_m",
            "center_circle_radius_m",
            "line_width_m",
        ):
            value = getattr(self, attr)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{attr} must be finite and >= 0, got {value!r}")
        if (self.goal_width_m > 0.0) != (self.goal_depth_m > 0.0):
            raise ValueError(
                "goal_width_m and goal_depth_m must both be > 0 (goals) or both 0 (no goals), "
                f"got {self.goal_width_m!r} and {self.goal_depth_m!r}"
            )
        if self.goal_width_m >= self.width_m:
            raise ValueError(
                f"goal_width_m must be < width_m={self.width_m}, got {self.goal_width_m!r}"
            )
        if self.has_goals and (
            self.goal_depth_m + self.goal_wall_thickness_m > self.boundary_width_m
        ):
            raise ValueError(
                "goal_depth_m + goal_wall_thickness_m must fit inside boundary_width_m="
                f"{self.boundary_width_m}, got {self.goal_depth_m!r} + "
                f"{self.goal_wall_thickness_m!r}"
            )
        if (self.defense_area_width_m > 0.0) != (self.defense_area_depth_m > 0.0):
            raise ValueError(
                "defense_area_width_m and defense_area_depth_m must both be > 0 or both 0, "
                f"got {self.defense_area_width_m!r} and {self.defense_area_depth_m!r}"
            )
        if self.defense_area_width_m > self.width_m:
            raise ValueError(
                f"defense_area_width_m must be <= width_m={self.width_m}, "
                f"got {self.defense_area_width_m!r}"
            )
        if self.defense_area_depth_m >= 0.5 * self.length_m:
            raise ValueError(
                f"defense_area_depth_m must be < length_m / 2={0.5 * self.length_m}, "
                f"got {self.defense_area_depth_m!r}"
            )
        if self.center_circle_radius_m >= 0.5 * min(self.length_m, self.width_m):
            raise ValueError(
                "center_circle_radius_m must be < half the smaller field dimension, "
                f"got {self.center_circle_radius_m!r}"
            )
        if isinstance(self.team_count_max, bool) or not isinstance(self.team_count_max, int):
            raise ValueError(f"team_count_max must be an int, got {self.team_count_max!r}")
        if self.team_count_max < 1:
            raise ValueError(f"team_count_max must be >= 1, got {self.team_count_max}")

    # ------------------------------------------------------------------ presets

    @classmethod
    def lab(cls) -> Field:
        """The paper's lab: a 5 m × 3 m floor with walls exactly at its edges.

        No goals, no defense areas, no boundary margin and no painted lines (an
        unmarked floor seen by the overhead camera); room for 2 robots a team.
        """
        return cls(
            name="lab",
            length_m=5.0,
            width_m=3.0,
            boundary_width_m=0.0,
            goal_width_m=0.0,
            goal_depth_m=0.0,
            goal_wall_thickness_m=0.0,
            defense_area_width_m=0.0,
            defense_area_depth_m=0.0,
            center_circle_radius_m=0.0,
            line_width_m=0.0,
            team_count_max=2,
        )

    @classmethod
    def division_b(cls) -> Field:
        """SSL Division B: 9 m × 6 m playing area, 0.3 m boundary to the walls.

        Goal 1.0 m wide, 0.18 m deep, 0.02 m walls; defense area 2 m (along y)
        × 1 m (along x); centre circle radius 0.5 m; lines 0.01 m; 6 robots a team.
        """
        return cls(
            name="division_b",
            length_m=9.0,
            width_m=6.0,
            boundary_width_m=0.3,
            goal_width_m=1.0,
            goal_depth_m=0.18,
            goal_wall_thickness_m=0.02,
            defense_area_width_m=2.0,
            defense_area_depth_m=1.0,
            center_circle_radius_m=0.5,
            line_width_m=0.01,
            team_count_max=6,
        )

    @classmethod
    def division_a(cls) -> Field:
        """SSL Division A: 12 m × 9 m playing area, 0.3 m boundary to the walls.

        Goal 1.8 m wide, 0.18 m deep, 0.02 m walls; defense area 3.6 m (along y)
        × 1.8 m (along x); centre circle radius 0.5 m; lines 0.01 m; 11 robots a team.
        """
        return cls(
            name="division_a",
            length_m=12.0,
            width_m=9.0,
            boundary_width_m=0.3,
            goal_width_m=1.8,
            goal_depth_m=0.18,
            goal_wall_thickness_m=0.02,
            defense_area_width_m=3.6,
            defense_area_depth_m=1.8,
            center_circle_radius_m=0.5,
            line_width_m=0.01,
            team_count_max=11,
        )

    # --------------------------------------------------------------- properties

    @property
    def half_length_m(self) -> float:
        """Half the playing length (m): x of the goal lines."""
        return 0.5 * self.length_m

    @property
    def half_width_m(self) -> float:
        """Half the playing width (m): |y| of the touch lines."""
        return 0.5 * self.width_m

    @property
    def wall_half_length_m(self) -> float:
        """|x| of the end walls (m): ``length_m / 2 + boundary_width_m``."""
        return 0.5 * self.length_m + self.boundary_width_m

    @property
    def wall_half_width_m(self) -> float:
        """|y| of the side walls (m): ``width_m / 2 + boundary_width_m``."""
        return 0.5 * self.width_m + self.boundary_width_m

    @property
    def has_goals(self) -> bool:
        """True if the field has goals."""
        return self.goal_width_m > 0.0

    @property
    def has_defense_areas(self) -> bool:
        """True if the field has defense areas."""
        return self.defense_area_width_m > 0.0

    # ----------------------------------------------------------------- geometry

    def wall_segments(self) -> tuple[Segment, ...]:
        """Inner faces of the walls (m), as segments.

        Order: the four outer walls (bottom y = −Wy, right x = +Wx, top y = +Wy,
        left x = −Wx, running counter-clockwise through the corners
        (±Wx, ±Wy) with ``Wx = wall_half_length_m``, ``Wy = wall_half_width_m``);
        then, if the field has goals, for the right (+x) goal and then the left
        (−x) goal: the back wall at ``x = ±(L/2 + goal_depth_m)`` and the two side
        walls at ``y = ±goal_width_m / 2`` from the goal line to the back wall.
        """
        wx = self.wall_half_length_m
        wy = self.wall_half_width_m
        segments: list[Segment] = [
            ((-wx, -wy), (wx, -wy)),
            ((wx, -wy), (wx, wy)),
            ((wx, wy), (-wx, wy)),
            ((-wx, wy), (-wx, -wy)),
        ]
        if self.has_goals:
            half_goal = 0.5 * self.goal_width_m
            for side in (1.0, -1.0):
                x_line = side * self.half_length_m
                x_back = side * (self.half_length_m + self.goal_depth_m)
                segments.append(((x_back, -half_goal), (x_back, half_goal)))
                segments.append(((x_line, -half_goal), (x_back, -half_goal)))
                segments.append(((x_line, half_goal), (x_back, half_goal)))
        return tuple(segments)

    def line_segments(self) -> tuple[Segment, ...]:
        """Centre lines of the painted straight field lines (m), for rendering.

        Empty for an unmarked floor (``line_width_m == 0``). Otherwise, in the
        order of SSL-Vision's geometry names: top touch line (y = +W/2), bottom
        touch line (y = −W/2), left goal line (x = −L/2), right goal line
        (x = +L/2), halfway line (x = 0), centre line (y = 0, goal to goal); then,
        if the field has defense areas, for the left (−x) and right (+x) areas:
        the penalty stretch parallel to the goal line and its two sides.
        """
        if self.line_width_m == 0.0:
            return ()
        hl = self.half_length_m
        hw = self.half_width_m
        segments: list[Segment] = [
            ((-hl, hw), (hl, hw)),
            ((-hl, -hw), (hl, -hw)),
            ((-hl, -hw), (-hl, hw)),
            ((hl, -hw), (hl, hw)),
            ((0.0, -hw), (0.0, hw)),
            ((-hl, 0.0), (hl, 0.0)),
        ]
        if self.has_defense_areas:
            half_def = 0.5 * self.defense_area_width_m
            for side in (-1.0, 1.0):
                x_goal = side * hl
                x_stretch = side * (hl - self.defense_area_depth_m)
                segments.append(((x_stretch, -half_def), (x_stretch, half_def)))
                segments.append(((x_goal, -half_def), (x_stretch, -half_def)))
                segments.append(((x_goal, half_def), (x_stretch, half_def)))
        return tuple(segments)

    def center_circle(self) -> tuple[Point, float] | None:
        """Centre-circle ``(centre_xy_m, radius_m)`` for rendering, or None if unmarked."""
        if self.line_width_m == 0.0 or self.center_circle_radius_m == 0.0:
            return None
        return (0.0, 0.0), self.center_circle_radius_m

    def contains(self, x_m: float, y_m: float, margin_m: float = 0.0) -> bool:
        """True if (x_m, y_m) lies inside the outer walls by at least ``margin_m`` (m).

        ``|x| <= wall_half_length_m − margin_m`` and ``|y| <= wall_half_width_m − margin_m``.
        """
        return (
            abs(x_m) <= self.wall_half_length_m - margin_m
            and abs(y_m) <= self.wall_half_width_m - margin_m
        )

    def inside_playing_area(self, x_m: float, y_m: float) -> bool:
        """True if (x_m, y_m) lies on the playing area (lines included): |x| <= L/2, |y| <= W/2."""
        return abs(x_m) <= self.half_length_m and abs(y_m) <= self.half_width_m

    # ------------------------------------------------------------ the rules' regions

    def goal(self, team: str) -> Goal | None:
        """The goal ``team`` defends (blue: at −x), or None on a field without goals."""
        if not self.has_goals:
            return None
        return Goal(team, -attack_sign(team) * self.half_length_m, self.goal_width_m,
                    self.goal_depth_m)

    def own_goal_center(self, team: str) -> Point:
        """Centre of the goal line of the goal ``team`` defends, m."""
        return (-attack_sign(team) * self.half_length_m, 0.0)

    def opponent_goal_center(self, team: str) -> Point:
        """Centre of the goal line of the goal ``team`` attacks, m."""
        return (attack_sign(team) * self.half_length_m, 0.0)

    def goal_containing(self, x_m: float, y_m: float) -> str | None:
        """The team whose goal the point lies in (past the goal line, within the
        mouth), or None: "blue" for the −x goal, "yellow" for the +x goal."""
        if not self.has_goals or abs(x_m) <= self.half_length_m:
            return None
        if abs(y_m) > 0.5 * self.goal_width_m:
            return None
        return "blue" if x_m < 0 else "yellow"

    def defense_area(self, team: str) -> DefenseArea | None:
        """The defense area in front of ``team``'s goal (line centres), or None without one."""
        if not self.has_defense_areas:
            return None
        return DefenseArea(team, self.half_length_m, attack_sign(team), 0.0,
                           self.defense_area_depth_m, 0.5 * self.defense_area_width_m)

    def in_defense_area(self, team: str, x_m: float, y_m: float, margin_m: float = 0.0) -> bool:
        """True if (x_m, y_m) lies in ``team``'s defense area grown by ``margin_m``
        (negative shrinks it); False on a field without defense areas."""
        area = self.defense_area(team)
        return area is not None and area.grown(margin_m).contains(x_m, y_m)
