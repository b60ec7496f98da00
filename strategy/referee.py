"""The automatic referee: SSL game-controller stages and commands from observations.

:class:`Referee` is called once per camera frame with the :class:`WorldState`
the team AIs see (vision, or noisy truth) and answers with a
:class:`RefereeState`; what it noticed is kept as :class:`GameEvent` records
(:attr:`Referee.events`, :meth:`Referee.drain_events`). It reads time only from
``WorldState.t_s`` (never the wall clock), holds no randomness and iterates
robots in the order they are observed, so the same frames give the same
output, bit for bit. It knows nothing of the simulator: touches, goals and
crashes are decided from the observed geometry and velocities alone.

Rule figures (SSL rules 2024, release 2024-05-22, RoboCup-SSL/ssl-rules;
section numbers of that release):

==================================================  ==========================  ============
what                                                figure                      rule
==================================================  ==========================  ============
half / half-time break                              300 s / 300 s (we: 5 s)     §4.4.1
match clock paused in HALT (optionally STOP too)    (clock_stops_in_stoppages)  §4.4.1
early end of the match                              10 goals, lead > 1          §4.4.3
STOP: robot speed, distance to the ball             < 1.5 m/s, ≥ 0.5 m          §5.1.1
ball placed: within / stationary / not before STOP  0.15 m / — / 2 s            §5.2
kick-off: ball at the field centre                  (0, 0)                      §5.3.2
valid free-kick position: from every field line     ≥ 0.2 m                     §5.3.3
                          from either defense area  ≥ 1 m                       §5.3.3
ball in play after a kick-off / free kick moved     0.05 m                      §5.4, §8.2
kick-off not taken                                  10 s (both divisions)       §5.4, App. D
free kick not taken                                 10 s Div B, 5 s Div A       §5.4, App. D
throw-in: from the touch line / from goal lines     0.2 m / ≥ 0.2 m             §6.1.1
goal kick: from the touch line / from the goal line 0.2 m / 1 m                 §6.2.1
corner kick: from the touch line / goal line        0.2 m / 0.2 m               §6.2.2
goal: ball fully enters the goal between the posts  —                           §7
goal invalid after a non-stopping foul of the team  2 s                         §7
no progress while both teams may play the ball      10 s Div B, 5 s Div A       §8.1, App. D
defense area includes its lines; robot distances
    from its nearest side (radius 0.09 m)           line width 0.01 m           §2.1.3
non-keeper entirely inside its own defense area
    touching the ball (multiple defenders)          stops play                  §8.4.1
    while the ball is in play (no touch)            recorded only               §8.4.1
attacker touching the ball while partially inside
    the opponent defense area                       non-stopping foul           §8.4.2
attacker partly inside the opponent defense area
    while the ball is in play (no touch)            recorded only (our choice)  §8.4.2
STOP / free kick until the ball is in play: robot
    to the opponent defense area                    ≥ 0.2 m; 2 s grace; stops   §8.4.1
crash: |Δv · n| between robots of both teams        > 1.5 m/s faster one fouls  §8.4.2
       both foul if | |v_a| − |v_b| |               < 0.3 m/s                   §8.4.2
a non-stopping foul is raised again after           2 s                         §8.4.2
robot stop speed: grace / once per robot, stoppage  2 s                         §8.4.3
==================================================  ==========================  ============

Flow of a match::

    NORMAL_FIRST_HALF_PRE  STOP (ball placed at the centre) → PREPARE_KICKOFF_<first>
                           → NORMAL_START  (the stage becomes NORMAL_FIRST_HALF)
    NORMAL_FIRST_HALF      play; every stoppage is STOP (+ placement) → restart
    NORMAL_HALF_TIME       HALT for ``half_time_break_s``
    NORMAL_SECOND_HALF_PRE STOP → PREPARE_KICKOFF_<other> → NORMAL_START
    NORMAL_SECOND_HALF     play
    POST_GAME              HALT; nothing changes any more

What the referee implements, and where it departs from the rules:

* **Stoppages.** Goal → STOP, ball to the centre, kick-off for the team that
  conceded. Ball out (fully across a touch or goal line, not a goal) → STOP,
  ball to the throw-in / goal-kick / corner-kick position, DIRECT_FREE for the
  opponent of the last toucher. The 2024 rules map every free kick to a direct
  free kick, which is the only kind the contract's :class:`Command` has. If
  nobody touched the ball since the last restart: over a touch line →
  FORCE_START at the throw-in position; over a goal line → goal kick for the
  defending team.
* **End of STOP.** The pending restart is issued once ``stop_min_duration_s``
  (2 s, §5.2) have passed *and* the ball lies within ``placement_tolerance_m``
  of the placement position, slower than ``ball_stationary_speed_mps``, with
  every robot at least ``restart_clearance_m`` from it — or, whatever the
  ball and robots do, after ``stop_max_duration_s`` (our choice: a referee
  that waits for ever stalls a simulated match). A kick-off goes on with
  NORMAL_START ``kickoff_preparation_s`` after PREPARE_KICKOFF (the human
  referee's call in real games).
* **Restarts not taken.** A kick-off or free kick whose ball has not moved
  0.05 m within the rule time → GameEvent ``"no_progress"`` (team = kicker) and
  FORCE_START (the rules only declare the ball in play; FORCE_START tells the
  teams so). In running play, a ball that stays within ``no_progress_radius_m``
  of one point for ``no_progress_time_s`` → ``"no_progress"`` (team None), STOP
  with the ball placed where it lies (moved to the nearest valid free-kick
  position), then FORCE_START.
* **Touches** (for the last toucher and the defense-area fouls; only while a
  team may play the ball): a robot touches the ball in a frame if the centre
  distance is at most ``robot_radius_m + ball_radius_m + touch_margin_m``, or if
  the ball's velocity changed by at least ``deflection_speed_change_mps`` since
  its last sighting and the robot lies within that distance plus
  ``deflection_reach_m`` of the ball's path between the two sightings (a fast
  deflection). The closest touching robot becomes the last toucher.
* **Goal / out.** A field line is *fully* crossed when the ball centre lies
  beyond the line's centre by half the line width plus the ball radius. A goal
  is the ball fully across a goal line within the mouth
  (:func:`strategy.rules.crossed_goal_mouth`): either seen inside the goal, or
  the straight path between two sightings (missing frames in between do not
  matter) crosses the goal line between the posts. The ball bouncing around
  in the net cannot count twice, since the game is already stopped. A ball
  that enters *and* leaves the goal while it is unseen is not detected. The
  ball height (§7, ≤ 0.15 m) and the robot count are not checked.
* **Fouls.** Each foul episode is recorded once: STOP fouls once per robot and
  stoppage (§8.4.3); a crash once per contact of a robot pair; a defense-area
  foul once per touching episode, once per stay inside an area, once per stay
  too close to one; the same foul of the same robot (pair) is not recorded
  again within ``foul_cooldown_s``. A violation that persists is not raised
  again every 2 s as §8.4.2 would (we count episodes).

  - ``"foul_stop_speed"`` / ``"foul_stop_distance"`` (recorded only): during
    STOP, after ``stop_grace_s`` and lasting ``stop_violation_persist_s`` (so a
    single noisy sample is no foul), a robot faster than 1.5 m/s, or with its
    centre closer than 0.5 m to the ball centre. The rules sanction the
    distance only by the referee's judgement (§8.4.3 note).
  - ``"foul_crash"`` (non-stopping, §8.4.2): at the first frame two robots of
    different teams are in contact (centres within ``2·robot_radius_m +
    crash_contact_margin_m``), the difference of their velocities *of the
    previous frame* (before the impact changed them) projected on the line
    between their centres exceeds 1.5 m/s: the faster robot fouls; if their
    speeds differ by less than 0.3 m/s, both do (one event per team).
  - ``"foul_defense_area"`` (the robot disc of ``robot_radius_m`` against the
    defense area including its lines, §2.1.3): (a) a non-keeper *entirely*
    inside its own defense area touching the ball (§8.4.1, multiple defenders):
    stops play when ``defender_foul_stops_play``; the rules award a penalty
    kick, which the contract cannot express, so the attackers get a DIRECT_FREE
    at the valid free-kick position nearest the ball instead. (b) An attacker
    touching the ball while *partially or entirely* inside the opponent defense
    area (§8.4.2): non-stopping, recorded. (c) While the ball is in play,
    without touching it: an attacker (any robot, keepers too) *partly* inside
    the opponent defense area, detail "attacker in defense area" — §8.4.2
    sanctions only the touch, so we take its extent, "partially or fully
    inside", and record it only; a non-keeper *entirely* inside its own defense
    area, detail "multiple defenders" — §8.4.1 asks only a "best effort to
    fully stay outside" (a judgement, no automatic sanction), so we take the
    touch foul's extent, "entirely inside", and record it only. Neither stops
    play nor invalidates a goal (they are not §8.4.2 fouls); one event from the
    first in-play frame the robot is inside until it leaves, and a stay that
    begins while the robot touches the ball there is covered by the touch foul
    (b). (d) During STOP and free kicks until the ball is in play, any robot
    (keepers too, either team) whose nearest side is closer than
    ``defense_area_distance_m`` (0.2 m) to the opponent defense area, detail
    "robot too close to opponent defense area" (§8.4.1): counted from
    ``stop_grace_s`` after the STOP began and lasting
    ``stop_violation_persist_s``, like the STOP fouls; one event per stay, even
    across the STOP it causes, which ends when the robot keeps the distance or
    the ball enters play. A stopping foul when
    ``defense_distance_foul_stops_play`` (default): in a free kick → STOP and a
    free kick for the other team at the valid position nearest the ball; in
    STOP the pending restart becomes that free kick, with the placement
    unchanged (our choice: the ball is being placed already), except a
    kick-off, which stands (halves and goals restart with one, §5.3.2). Both
    teams fouling in one STOP: the last foul decides the restart (§5.3.4 names
    FORCE_START for "both teams are at fault"; not handled).
  - A goal scored by a team within ``foul_invalidates_goal_s`` of one of its
    non-stopping fouls is invalid (§7): GameEvent ``"invalid_goal"`` and the
    game goes on as if the ball had crossed the goal line outside the goal.

Events (:class:`GameEvent` kind: team, robot_id, x_m/y_m):

* ``"goal"``: the scorer, the scoring robot if the last toucher was of that
  team (None for an own goal); where the ball centre crossed the goal line.
* ``"invalid_goal"``: the would-be scorer, likewise; where it crossed.
* ``"ball_out"``: the last toucher's team and robot (None if nobody touched
  it since the restart); where the ball centre crossed the line.
* ``"foul_crash"``, ``"foul_defense_area"``, ``"foul_stop_speed"``,
  ``"foul_stop_distance"``: the fouling team and robot; the robot's position
  (for a crash the midpoint of the two robots).
* ``"no_progress"``: the team that did not take its kick-off or free kick, or
  None in running play; the ball's position.

Every event's ``detail`` says what happened and which restart follows.

Not implemented (the contract has no commands for them, or they need a
human): penalty kicks, yellow/red cards and the foul counter, timeouts,
overtime and shoot-out, robot substitution, automatic ball placement by the
teams (the match runner places the ball during STOP) and its interference
foul, double touch, excessive dribbling, ball speed, pushing, keeper holding
the ball, robots too close to the ball during an opponent free kick, and the
aimless-kick rule of Division B (§6.2.3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from strategy.types import (
    TEAMS,
    BallObservation,
    Command,
    GameEvent,
    RefereeState,
    RobotObservation,
    Stage,
    WorldState,
    attack_sign,
    other_team,
)
from vision.field import Field

__all__ = ["Referee", "RefereeConfig", "free_kick_position"]

_EPS_S = 1e-9
"""Tolerance on time comparisons (s), so a deadline that falls on a frame time
is met on that frame despite floating-point rounding."""

_PLAY_COMMANDS = (
    Command.NORMAL_START,
    Command.FORCE_START,
    Command.DIRECT_FREE_BLUE,
    Command.DIRECT_FREE_YELLOW,
)
"""Commands during which a team may touch the ball."""

_HALVES = (Stage.NORMAL_FIRST_HALF, Stage.NORMAL_SECOND_HALF)


@dataclass(frozen=True, slots=True)
class RefereeConfig:
    """Every threshold of the :class:`Referee` (SI units; defaults: Division B).

    Rule numbers refer to the SSL rules 2024 (see the module docstring).

    Attributes:
        keeper_id: robot id of each team's goalkeeper (§4.3.5).
        first_kickoff_team: team kicking off the first half; the other team
            kicks off the second half (§4.3.4).
        robot_radius_m: robot radius, m (≤ 0.09 m by the rules).
        ball_radius_m: ball radius, m (43 mm ball).
        touch_margin_m: extra centre distance at which a robot still touches
            the ball (dribbler reach, vision noise), m.
        deflection_speed_change_mps: change of the ball velocity between two
            sightings that marks a touch by a robot near its path, m/s.
        deflection_reach_m: how much farther than the touch distance that
            robot may be from the ball's path, m.
        ball_in_play_distance_m: distance the ball must move after a kick-off
            or free kick to be in play, m (§5.4).
        half_time_break_s: half-time break, s of simulated time (rules: 300 s,
            §4.4.1; default 5 s so simulated matches do not idle).
        clock_stops_in_stoppages: True: the half's clock runs only while a team
            may play the ball; False (default): it runs from the kick-off on and
            pauses only in HALT, as the SSL game controller's stage timer does
            (STOP and restarts count as playing time), so a 600 s match is
            600 s of simulated time plus the half-time break.
        stop_min_duration_s: shortest STOP before a restart, s (§5.2).
        stop_max_duration_s: longest STOP; the restart follows then whether or
            not the ball is placed and the robots are clear, s (our choice).
        kickoff_preparation_s: PREPARE_KICKOFF → NORMAL_START, s (our choice).
        placement_tolerance_m: the ball counts as placed within this distance
            of the placement position, m (§5.2).
        ball_stationary_speed_mps: ... and slower than this, m/s (§5.2).
        restart_clearance_m: robots count as clear of the ball for the restart
            at this centre distance (a bit under the 0.5 m STOP distance so
            vision noise does not hold the game), m.
        stop_ball_distance_m: distance every robot keeps from the ball during
            STOP, m (§5.1.1).
        stop_speed_limit_mps: robot speed limit during STOP, m/s (§5.1.1).
        stop_grace_s: time after STOP before its fouls and the too-close-to-the-
            defense-area foul count, s (§8.4.3, §8.4.1).
        stop_violation_persist_s: how long such a violation must last after the
            grace period to be a foul, s (our choice: 6 frames at 60 Hz).
        kickoff_timeout_s: time to take a kick-off, s (§5.4, App. D).
        free_kick_timeout_s: time to take a free kick, s (§5.4, App. D).
        no_progress_time_s: time without progress in running play, s (§8.1).
        no_progress_radius_m: the ball "makes no progress" while it stays
            within this distance of one point, m (our choice).
        crash_speed_mps: projected speed difference above which a contact is
            a crash, m/s (§8.4.2).
        crash_drawn_speed_difference_mps: speed difference under which both
            robots of a crash foul, m/s (§8.4.2).
        crash_contact_margin_m: extra centre distance (beyond two radii) at
            which two robots count as in contact, m.
        foul_cooldown_s: the same foul of the same robot (pair) is not recorded
            again within this time, s (§8.4.2: 2 s).
        defender_foul_stops_play: a non-keeper touching the ball entirely inside
            its own defense area stops play (free kick for the opponent).
        defense_area_distance_m: during STOP and free kicks, before the ball is
            in play, every robot keeps its nearest side this far from the
            opponent defense area, m (§8.4.1).
        defense_distance_foul_stops_play: a robot closer than
            ``defense_area_distance_m`` is a stopping foul (free kick for the
            other team, §8.4.1); False records it only.
        foul_invalidates_goal_s: a team's goal is invalid this soon after one of
            its non-stopping fouls, s (§7); 0 disables.
        line_clearance_m: free kicks, throw-ins and corners lie this far inside
            the field lines, m (§5.3.3, §6.1.1, §6.2.2).
        defense_area_clearance_m: free kicks lie this far from either defense
            area, m (§5.3.3).
        goal_kick_distance_m: goal kicks lie this far from the goal line, m
            (§6.2.1).
        early_termination_goals: the match ends once a team has this many goals
            and leads by more than one (§4.4.3); 0 disables.
    """

    keeper_id: int = 0
    first_kickoff_team: str = "blue"
    robot_radius_m: float = 0.09
    ball_radius_m: float = 0.0215
    touch_margin_m: float = 0.02
    deflection_speed_change_mps: float = 0.5
    deflection_reach_m: float = 0.1
    ball_in_play_distance_m: float = 0.05
    half_time_break_s: float = 5.0
    clock_stops_in_stoppages: bool = False
    stop_min_duration_s: float = 2.0
    stop_max_duration_s: float = 10.0
    kickoff_preparation_s: float = 3.0
    placement_tolerance_m: float = 0.15
    ball_stationary_speed_mps: float = 0.1
    restart_clearance_m: float = 0.45
    stop_ball_distance_m: float = 0.5
    stop_speed_limit_mps: float = 1.5
    stop_grace_s: float = 2.0
    stop_violation_persist_s: float = 0.1
    kickoff_timeout_s: float = 10.0
    free_kick_timeout_s: float = 10.0
    no_progress_time_s: float = 10.0
    no_progress_radius_m: float = 0.1
    crash_speed_mps: float = 1.5
    crash_drawn_speed_difference_mps: float = 0.3
    crash_contact_margin_m: float = 0.02
    foul_cooldown_s: float = 2.0
    defender_foul_stops_play: bool = True
    defense_area_distance_m: float = 0.2
    defense_distance_foul_stops_play: bool = True
    foul_invalidates_goal_s: float = 2.0
    line_clearance_m: float = 0.2
    defense_area_clearance_m: float = 1.0
    goal_kick_distance_m: float = 1.0
    early_termination_goals: int = 10

    _POSITIVE = (
        "robot_radius_m", "ball_radius_m", "ball_in_play_distance_m", "placement_tolerance_m",
        "ball_stationary_speed_mps", "restart_clearance_m", "stop_ball_distance_m",
        "stop_speed_limit_mps", "kickoff_timeout_s", "free_kick_timeout_s",
        "no_progress_time_s", "no_progress_radius_m", "crash_speed_mps",
    )

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in ("keeper_id", "early_termination_goals"):
                if isinstance(value, bool) or not isinstance(value, int):
                    raise ValueError(f"{f.name} must be an int, got {value!r}")
            elif f.name == "first_kickoff_team":
                if value not in TEAMS:
                    raise ValueError(f"first_kickoff_team must be one of {TEAMS}, got {value!r}")
            elif f.type in ("bool", bool):
                if not isinstance(value, bool):
                    raise ValueError(f"{f.name} must be a bool, got {value!r}")
            else:
                if isinstance(value, bool) or not isinstance(value, int | float):
                    raise ValueError(f"{f.name} must be a number, got {value!r}")
                if not math.isfinite(value) or value < 0.0:
                    raise ValueError(f"{f.name} must be finite and >= 0, got {value!r}")
                if f.name in self._POSITIVE and value == 0.0:
                    raise ValueError(f"{f.name} must be > 0, got {value!r}")
        if not 0 <= self.keeper_id <= 15:
            raise ValueError(f"keeper_id must be in 0..15, got {self.keeper_id}")
        if self.early_termination_goals < 0:
            raise ValueError(
                f"early_termination_goals must be >= 0, got {self.early_termination_goals}")
        if self.stop_max_duration_s < self.stop_min_duration_s:
            raise ValueError(
                f"stop_max_duration_s ({self.stop_max_duration_s}) must be >= "
                f"stop_min_duration_s ({self.stop_min_duration_s})")

    @classmethod
    def division_b(cls) -> RefereeConfig:
        """Division B timings (the defaults): free kick and no progress 10 s (App. D)."""
        return cls()

    @classmethod
    def division_a(cls) -> RefereeConfig:
        """Division A timings: free kick and no progress 5 s (§5.4, §8.1, App. D)."""
        return cls(free_kick_timeout_s=5.0, no_progress_time_s=5.0)


# --------------------------------------------------------------------- geometry


def _clamp(value: float, low: float, high: float) -> float:
    return low if value < low else high if value > high else value


def _sign(value: float) -> float:
    """+1 for value >= 0, else −1 (ties go to +y / +x)."""
    return 1.0 if value >= 0.0 else -1.0


def _point_segment_distance(px: float, py: float, ax: float, ay: float,
                            bx: float, by: float) -> float:
    """Distance from P to the segment AB, m."""
    dx, dy = bx - ax, by - ay
    length_sq = dx * dx + dy * dy
    s = 0.0 if length_sq == 0.0 else _clamp(((px - ax) * dx + (py - ay) * dy) / length_sq, 0.0, 1.0)
    return math.hypot(px - (ax + s * dx), py - (ay + s * dy))


def _defense_area_local(field: Field, team: str, x_m: float, y_m: float) -> tuple[float, float]:
    """(u, y): u = depth into the field from ``team``'s goal line, m."""
    return field.half_length_m + attack_sign(team) * x_m, y_m


def _distance_to_defense_area(field: Field, team: str, x_m: float, y_m: float) -> float:
    """Distance from a point to ``team``'s defense area (0 inside), m; inf without one."""
    if not field.has_defense_areas:
        return math.inf
    u, y = _defense_area_local(field, team, x_m, y_m)
    half_w = 0.5 * field.defense_area_width_m
    du = max(0.0 - u, 0.0, u - field.defense_area_depth_m)
    dy = max(abs(y) - half_w, 0.0)
    return math.hypot(du, dy)


def _robot_gap_to_defense_area(field: Field, team: str, x_m: float, y_m: float,
                               radius_m: float) -> float:
    """Distance from a robot's nearest side to ``team``'s defense area, m; inf without one.

    The area includes its boundary lines (§2.1.3: "lines belong to the areas of
    which they are boundaries"; "distances from a robot are measured from its
    nearest side"): gap = d(centre, rectangle of line centres) − line_width/2 −
    radius. Negative: the robot disc overlaps the area (partly inside).
    """
    return _distance_to_defense_area(field, team, x_m, y_m) - 0.5 * field.line_width_m - radius_m


def _robot_entirely_inside(field: Field, team: str, x_m: float, y_m: float,
                           radius_m: float) -> bool:
    """True if the whole robot disc lies in ``team``'s defense area, its lines included."""
    return field.in_defense_area(team, x_m, y_m, margin_m=0.5 * field.line_width_m - radius_m)


def free_kick_position(field: Field, x_m: float, y_m: float, line_clearance_m: float = 0.2,
                       defense_area_clearance_m: float = 1.0) -> tuple[float, float]:
    """The valid free-kick position nearest to (x_m, y_m) (SSL rules 2024 §5.3.3), m.

    Valid means at least ``line_clearance_m`` inside every field line and at
    least ``defense_area_clearance_m`` from either defense area. The point is
    first clamped into the field less the line clearance; then, if it lies
    closer than the clearance to a defense area, it moves to the nearest point
    at that distance: straight away from the area's nearest point when outside
    the area, through the nearer of the front or side edges when inside (never
    towards the goal line); finally it is clamped into the field again (which
    only matters on a field too small for both clearances).
    """
    hx = field.half_length_m - line_clearance_m
    hy = field.half_width_m - line_clearance_m
    x, y = _clamp(x_m, -hx, hx), _clamp(y_m, -hy, hy)
    if field.has_defense_areas and defense_area_clearance_m > 0.0:
        depth = field.defense_area_depth_m
        half_w = 0.5 * field.defense_area_width_m
        for team in TEAMS:
            u, v = _defense_area_local(field, team, x, y)
            qu, qv = _clamp(u, 0.0, depth), _clamp(v, -half_w, half_w)
            d = math.hypot(u - qu, v - qv)
            if d >= defense_area_clearance_m:
                continue
            if d > 0.0:
                scale = defense_area_clearance_m / d
                u, v = qu + (u - qu) * scale, qv + (v - qv) * scale
            elif depth + defense_area_clearance_m - u <= half_w + defense_area_clearance_m - abs(v):
                u = depth + defense_area_clearance_m
            else:
                v = _sign(v) * (half_w + defense_area_clearance_m)
            # back from (u, v): x = (u − L/2) / attack_sign(team)
            x, y = (u - field.half_length_m) * attack_sign(team), v
        x, y = _clamp(x, -hx, hx), _clamp(y, -hy, hy)
    return (float(x), float(y))


# ---------------------------------------------------------------------- referee


class Referee:
    """Automatic referee for one match (SSL game-controller semantics).

    Args:
        field: the field played on (goal, defense-area and line geometry).
        half_duration_s: playing time of each half, s (> 0; rules 300 s).
        config: thresholds; :meth:`RefereeConfig.division_a` for Division A.

    Call :meth:`update` once per camera frame, in time order. See the module
    docstring for the stages, commands, events and rule figures.

    Raises:
        ValueError: on an invalid field, duration or config.
    """

    def __init__(self, field: Field, half_duration_s: float = 300.0,
                 config: RefereeConfig = RefereeConfig()) -> None:
        if not isinstance(field, Field):
            raise ValueError(f"field must be a sim2d.Field, got {type(field).__name__}")
        if (isinstance(half_duration_s, bool) or not isinstance(half_duration_s, int | float)
                or not math.isfinite(half_duration_s) or half_duration_s <= 0.0):
            raise ValueError(f"half_duration_s must be finite and > 0, got {half_duration_s!r}")
        if not isinstance(config, RefereeConfig):
            raise ValueError(f"config must be a RefereeConfig, got {type(config).__name__}")
        self._field = field
        self._half_s = float(half_duration_s)
        self._cfg = config
        self._events: list[GameEvent] = []
        self._drained = 0
        # stage, command
        self._t_prev: float | None = None
        self._stage = Stage.NORMAL_FIRST_HALF_PRE
        self._command = Command.HALT
        self._counter = -1
        self._t_command = 0.0
        self._goals = {"blue": 0, "yellow": 0}
        self._placement: tuple[float, float] | None = None
        self._pending: Command | None = None
        self._kickoff_team = config.first_kickoff_team
        self._in_play = False
        self._in_play_ref = (0.0, 0.0)
        # clocks: play time used before the current run, and where the run began
        self._clock_used_s = 0.0
        self._clock_run_from: float | None = None
        self._break_from = 0.0
        # what was seen last
        self._ball_prev: BallObservation | None = None
        self._robots_prev: dict[tuple[str, int], RobotObservation] = {}
        # touches and fouls
        self._last_touch: RobotObservation | None = None
        self._touching: list[RobotObservation] = []
        self._contacts: dict[tuple[int, int], bool] = {}
        self._defense_active: dict[tuple[str, str, int], bool] = {}
        self._presence_active: dict[tuple[str, str, int], bool] = {}
        self._close_since: dict[tuple[str, int], float] = {}
        self._close_handled: dict[tuple[str, int], bool] = {}
        self._t_stop = 0.0
        self._foul_last_t: dict[tuple[str, str, int, int], float] = {}
        self._nonstop_foul_t: dict[str, float] = {}
        self._stop_since: dict[tuple[str, str, int], float] = {}
        self._stop_recorded: dict[tuple[str, str, int], bool] = {}
        # no progress in running play
        self._np_anchor: tuple[float, float] | None = None
        self._np_since = 0.0

    # ------------------------------------------------------------------ public

    @property
    def config(self) -> RefereeConfig:
        """The thresholds in use."""
        return self._cfg

    @property
    def events(self) -> list[GameEvent]:
        """Every event recorded so far, in order (a copy)."""
        return list(self._events)

    def drain_events(self) -> list[GameEvent]:
        """The events recorded since the previous call (all of them the first time)."""
        new = self._events[self._drained:]
        self._drained = len(self._events)
        return new

    def update(self, state: WorldState) -> RefereeState:
        """Referee one frame; returns the stage, command, score and placement.

        The first frame starts the match (STOP, ball to the centre, at
        ``state.t_s``; command_counter 0). After POST_GAME nothing changes: every
        call returns HALT, the final score and the same counter (``t_s`` follows
        the frames).

        Raises:
            ValueError: if ``state.t_s`` is not finite or earlier than the previous frame's.
        """
        t = float(state.t_s)
        if not math.isfinite(t):
            raise ValueError(f"state.t_s must be finite, got {state.t_s!r}")
        if self._t_prev is not None and t < self._t_prev:
            raise ValueError(f"state.t_s went back in time: {t} < {self._t_prev}")
        if self._stage is Stage.POST_GAME:
            self._t_prev = t
            return self._output(t)
        ball = state.ball
        if ball is not None and not (math.isfinite(ball.x_m) and math.isfinite(ball.y_m)):
            ball = None
        robots = [r for r in state.robots
                  if r.team in TEAMS and math.isfinite(r.x_m) and math.isfinite(r.y_m)]
        if self._t_prev is None:
            self._enter_stop(t, (0.0, 0.0), self._kickoff_command(self._kickoff_team))
        if not self._advance_stage(t):
            self._referee_frame(t, ball, robots)
        self._set_clock(t)
        self._t_prev = t
        if ball is not None:
            self._ball_prev = ball
        self._robots_prev = {(r.team, r.robot_id): r for r in robots}
        return self._output(t)

    # ------------------------------------------------------------- one frame

    def _referee_frame(self, t: float, ball: BallObservation | None,
                       robots: list[RobotObservation]) -> None:
        """Everything but the stage clock, in priority order."""
        cfg = self._cfg
        self._track_touches(ball, robots)
        if self._command is not Command.HALT:
            self._check_crashes(t, robots)
        if self._command in _PLAY_COMMANDS:
            if not self._in_play:
                self._check_ball_in_play(t, ball)
            if self._in_play:
                if self._check_ball_left(t, ball) or self._check_defense_area(t, ball):
                    return
                self._check_area_presence(t, robots)
                self._check_no_progress(t, ball)
            elif (not self._check_defense_area(t, ball)
                  and self._command in (Command.DIRECT_FREE_BLUE, Command.DIRECT_FREE_YELLOW)):
                self._check_too_close(t, ball, robots)
        elif self._command is Command.STOP:
            self._check_stop_fouls(t, ball, robots)
            self._check_too_close(t, ball, robots)
            self._check_stop_done(t, ball, robots)
        elif (self._command in (Command.PREPARE_KICKOFF_BLUE, Command.PREPARE_KICKOFF_YELLOW)
              and t >= self._t_command + cfg.kickoff_preparation_s - _EPS_S):
            if self._stage is Stage.NORMAL_FIRST_HALF_PRE:
                self._stage = Stage.NORMAL_FIRST_HALF
            elif self._stage is Stage.NORMAL_SECOND_HALF_PRE:
                self._stage = Stage.NORMAL_SECOND_HALF
            self._start_restart(t, Command.NORMAL_START, ball, (0.0, 0.0))

    # ------------------------------------------------------- stages and clock

    def _clock_runs(self) -> bool:
        """True while the half's clock runs (§4.4.1)."""
        if self._stage not in _HALVES:
            return False
        return (not self._cfg.clock_stops_in_stoppages) or self._command in _PLAY_COMMANDS

    def _set_clock(self, t: float) -> None:
        """Start or stop the half's clock after this frame's decisions."""
        runs = self._clock_runs()
        if runs and self._clock_run_from is None:
            self._clock_run_from = t
        elif not runs and self._clock_run_from is not None:
            self._clock_used_s += t - self._clock_run_from
            self._clock_run_from = None

    def _half_time_left(self, t: float) -> float:
        used = self._clock_used_s
        if self._clock_run_from is not None:
            used += t - self._clock_run_from
        return self._half_s - used

    def _advance_stage(self, t: float) -> bool:
        """End of a half or of the half-time break; True if the stage changed."""
        if self._stage in _HALVES and self._half_time_left(t) <= _EPS_S:
            if self._stage is Stage.NORMAL_FIRST_HALF:
                self._stage = Stage.NORMAL_HALF_TIME
                self._break_from = t
            else:
                self._stage = Stage.POST_GAME
            self._clock_used_s, self._clock_run_from = self._half_s, None
            self._halt(t)
            return True
        if (self._stage is Stage.NORMAL_HALF_TIME
                and t >= self._break_from + self._cfg.half_time_break_s - _EPS_S):
            self._stage = Stage.NORMAL_SECOND_HALF_PRE
            self._clock_used_s, self._clock_run_from = 0.0, None
            self._kickoff_team = other_team(self._cfg.first_kickoff_team)
            self._enter_stop(t, (0.0, 0.0), self._kickoff_command(self._kickoff_team))
            return True
        return False

    def _output(self, t: float) -> RefereeState:
        if self._stage in _HALVES:
            left = max(0.0, self._half_time_left(t))
        elif self._stage in (Stage.NORMAL_FIRST_HALF_PRE, Stage.NORMAL_SECOND_HALF_PRE):
            left = self._half_s
        elif self._stage is Stage.NORMAL_HALF_TIME:
            left = max(0.0, self._break_from + self._cfg.half_time_break_s - t)
        else:
            left = 0.0
        return RefereeState(
            t_s=t,
            stage=self._stage,
            command=self._command,
            command_counter=self._counter,
            blue_goals=self._goals["blue"],
            yellow_goals=self._goals["yellow"],
            ball_placement_xy=self._placement,
            ball_in_play=self._in_play and self._command in _PLAY_COMMANDS,
            stage_time_left_s=left,
        )

    # ---------------------------------------------------------------- commands

    @staticmethod
    def _kickoff_command(team: str) -> Command:
        return Command.PREPARE_KICKOFF_BLUE if team == "blue" else Command.PREPARE_KICKOFF_YELLOW

    @staticmethod
    def _free_kick_command(team: str) -> Command:
        return Command.DIRECT_FREE_BLUE if team == "blue" else Command.DIRECT_FREE_YELLOW

    def _issue(self, t: float, command: Command) -> None:
        self._command = command
        self._counter += 1
        self._t_command = t

    def _halt(self, t: float) -> None:
        self._issue(t, Command.HALT)
        self._placement = None
        self._pending = None
        self._in_play = False
        self._np_anchor = None
        self._defense_active = {}
        self._presence_active = {}
        self._close_since.clear()
        self._close_handled.clear()

    def _enter_stop(self, t: float, placement: tuple[float, float], pending: Command) -> None:
        """STOP with the ball to be placed at ``placement``, then ``pending``."""
        self._issue(t, Command.STOP)
        self._placement = placement
        self._pending = pending
        self._in_play = False
        self._np_anchor = None
        self._defense_active = {}
        self._presence_active = {}
        self._t_stop = t
        self._stop_since.clear()
        self._stop_recorded.clear()

    def _start_restart(self, t: float, command: Command, ball: BallObservation | None,
                       fallback_xy: tuple[float, float]) -> None:
        """Issue NORMAL_START, DIRECT_FREE_* or FORCE_START: a team may play the ball."""
        self._issue(t, command)
        self._in_play_ref = (ball.x_m, ball.y_m) if ball is not None else fallback_xy
        self._last_touch = None
        self._in_play = False
        if command is Command.FORCE_START:
            self._set_in_play(t, ball)

    def _set_in_play(self, t: float, ball: BallObservation | None) -> None:
        self._in_play = True
        self._close_since.clear()  # the distance to the defense areas is free again
        self._close_handled.clear()
        self._np_anchor = (ball.x_m, ball.y_m) if ball is not None else self._in_play_ref
        self._np_since = t

    def _record(self, event: GameEvent) -> None:
        self._events.append(event)

    # ------------------------------------------------------------------- STOP

    def _check_stop_fouls(self, t: float, ball: BallObservation | None,
                          robots: list[RobotObservation]) -> None:
        """Robot stop speed and distance to the ball (§5.1.1, §8.4.3)."""
        cfg = self._cfg
        grace_end = self._t_command + cfg.stop_grace_s
        for r in robots:
            speed = math.hypot(r.vx_mps, r.vy_mps)
            distance = (math.hypot(r.x_m - ball.x_m, r.y_m - ball.y_m)
                        if ball is not None else math.inf)
            checks = (
                ("foul_stop_speed", speed > cfg.stop_speed_limit_mps,
                 f"{speed:.2f} m/s during STOP (limit {cfg.stop_speed_limit_mps} m/s)"),
                ("foul_stop_distance", distance < cfg.stop_ball_distance_m,
                 f"{distance:.2f} m from the ball during STOP "
                 f"(minimum {cfg.stop_ball_distance_m} m)"),
            )
            for kind, violating, detail in checks:
                key = (kind, r.team, r.robot_id)
                if key in self._stop_recorded:
                    continue
                if not violating:
                    self._stop_since.pop(key, None)
                    continue
                since = self._stop_since.setdefault(key, t)
                if t >= max(since, grace_end) + cfg.stop_violation_persist_s - _EPS_S:
                    self._stop_recorded[key] = True
                    self._record(GameEvent(t, kind, r.team, r.robot_id, r.x_m, r.y_m, detail))

    def _check_stop_done(self, t: float, ball: BallObservation | None,
                         robots: list[RobotObservation]) -> None:
        """Issue the pending restart once the ball is placed and the robots clear (§5.2)."""
        cfg = self._cfg
        elapsed = t - self._t_command
        if elapsed < cfg.stop_min_duration_s - _EPS_S or self._pending is None:
            return
        ready = elapsed >= cfg.stop_max_duration_s - _EPS_S
        if not ready and ball is not None and self._placement is not None:
            placed = (math.hypot(ball.x_m - self._placement[0], ball.y_m - self._placement[1])
                      <= cfg.placement_tolerance_m
                      and math.hypot(ball.vx_mps, ball.vy_mps) <= cfg.ball_stationary_speed_mps)
            clear = all(math.hypot(r.x_m - ball.x_m, r.y_m - ball.y_m) >= cfg.restart_clearance_m
                        for r in robots)
            ready = placed and clear
        if not ready:
            return
        pending, placement = self._pending, self._placement or (0.0, 0.0)
        self._pending = None
        self._placement = None
        if pending in (Command.PREPARE_KICKOFF_BLUE, Command.PREPARE_KICKOFF_YELLOW):
            self._kickoff_team = "blue" if pending is Command.PREPARE_KICKOFF_BLUE else "yellow"
            self._issue(t, pending)
            self._in_play = False
        else:
            self._start_restart(t, pending, ball, placement)

    # ---------------------------------------------------------------- in play

    def _check_ball_in_play(self, t: float, ball: BallObservation | None) -> None:
        """Kick-off / free kick: in play after 0.05 m, FORCE_START after the timeout (§5.4)."""
        cfg = self._cfg
        if ball is not None and (math.hypot(ball.x_m - self._in_play_ref[0],
                                            ball.y_m - self._in_play_ref[1])
                                 >= cfg.ball_in_play_distance_m):
            self._set_in_play(t, ball)
            return
        if self._command is Command.NORMAL_START:
            team, timeout, what = self._kickoff_team, cfg.kickoff_timeout_s, "kick-off"
        else:
            team, timeout, what = self._command.team, cfg.free_kick_timeout_s, "free kick"
        if t >= self._t_command + timeout - _EPS_S:
            x, y = (ball.x_m, ball.y_m) if ball is not None else self._in_play_ref
            self._record(GameEvent(t, "no_progress", team, None, x, y,
                                   f"{what} for {team} not taken within {timeout:g} s "
                                   f"-> FORCE_START"))
            self._issue(t, Command.FORCE_START)
            self._last_touch = None
            self._set_in_play(t, ball)

    def _check_no_progress(self, t: float, ball: BallObservation | None) -> bool:
        """Running play: the ball stuck near one point → STOP, placement, FORCE_START (§8.1)."""
        cfg = self._cfg
        if ball is not None and (self._np_anchor is None or math.hypot(
                ball.x_m - self._np_anchor[0], ball.y_m - self._np_anchor[1])
                > cfg.no_progress_radius_m):
            self._np_anchor, self._np_since = (ball.x_m, ball.y_m), t
        if self._np_anchor is None or t < self._np_since + cfg.no_progress_time_s - _EPS_S:
            return False
        x, y = (ball.x_m, ball.y_m) if ball is not None else self._np_anchor
        placement = self._valid_position(x, y)
        self._record(GameEvent(t, "no_progress", None, None, x, y,
                               f"ball within {cfg.no_progress_radius_m:g} m for "
                               f"{cfg.no_progress_time_s:g} s -> STOP, FORCE_START at "
                               f"({placement[0]:.3f}, {placement[1]:.3f})"))
        self._enter_stop(t, placement, Command.FORCE_START)
        return True

    def _valid_position(self, x_m: float, y_m: float) -> tuple[float, float]:
        cfg = self._cfg
        return free_kick_position(self._field, x_m, y_m, cfg.line_clearance_m,
                                  cfg.defense_area_clearance_m)

    # ---------------------------------------------------------------- touches

    def _track_touches(self, ball: BallObservation | None,
                       robots: list[RobotObservation]) -> None:
        """Robots touching the ball this frame; the closest is the last toucher."""
        self._touching = []
        if ball is None or self._command not in _PLAY_COMMANDS:
            return
        cfg = self._cfg
        reach = cfg.robot_radius_m + cfg.ball_radius_m + cfg.touch_margin_m
        prev = self._ball_prev
        deflected = prev is not None and (math.hypot(ball.vx_mps - prev.vx_mps,
                                                     ball.vy_mps - prev.vy_mps)
                                          >= cfg.deflection_speed_change_mps)
        best: RobotObservation | None = None
        best_d = math.inf
        for r in robots:
            d = math.hypot(r.x_m - ball.x_m, r.y_m - ball.y_m)
            touching = d <= reach
            if not touching and deflected and prev is not None:
                d = _point_segment_distance(r.x_m, r.y_m, prev.x_m, prev.y_m, ball.x_m, ball.y_m)
                touching = d <= reach + cfg.deflection_reach_m
            if touching:
                self._touching.append(r)
                if d < best_d:
                    best, best_d = r, d
        if best is not None:
            self._last_touch = best

    # ------------------------------------------------------------ goal and out

    def _check_ball_left(self, t: float, ball: BallObservation | None) -> bool:
        """Goal (§7) or ball out (§6); True if play stopped."""
        if ball is None:
            return False
        field = self._field
        margin = 0.5 * field.line_width_m + self._cfg.ball_radius_m
        full_x = field.half_length_m + margin
        full_y = field.half_width_m + margin
        x1, y1 = ball.x_m, ball.y_m
        beyond_x, beyond_y = abs(x1) > full_x, abs(y1) > full_y
        if not (beyond_x or beyond_y):
            return False
        prev = self._ball_prev
        x0, y0 = (prev.x_m, prev.y_m) if prev is not None else (x1, y1)
        sx, sy = _sign(x1), _sign(y1)
        # fraction of the path prev → now at which the ball fully crossed each line
        s_goal = self._crossing_fraction(x0, x1, sx * full_x) if beyond_x else math.inf
        s_touch = self._crossing_fraction(y0, y1, sy * full_y) if beyond_y else math.inf
        if beyond_x and s_goal <= s_touch:
            y_full = y0 + s_goal * (y1 - y0)
            conceding = field.goal_containing(x1 - sx * margin, y_full)
            if (conceding is None and field.has_goals
                    and abs(x1) <= field.half_length_m + field.goal_depth_m):
                conceding = field.goal_containing(x1 - sx * margin, y1)  # seen in the goal
            s_line = self._crossing_fraction(x0, x1, sx * field.half_length_m)
            crossing = (sx * field.half_length_m, y0 + s_line * (y1 - y0))
            if conceding is not None:
                self._goal(t, conceding, crossing)
            else:
                self._goal_line_out(t, sx, crossing, "ball_out")
            return True
        s_line = self._crossing_fraction(y0, y1, sy * field.half_width_m)
        crossing = (x0 + s_line * (x1 - x0), sy * field.half_width_m)
        self._touch_line_out(t, crossing)
        return True

    @staticmethod
    def _crossing_fraction(a0: float, a1: float, line: float) -> float:
        """Fraction s ∈ [0, 1] of the way a0 → a1 at which the coordinate reaches ``line``."""
        if a1 == a0:
            return 0.0
        return _clamp((line - a0) / (a1 - a0), 0.0, 1.0)

    def _toucher_text(self) -> str:
        toucher = self._last_touch
        return "nobody" if toucher is None else f"{toucher.team} {toucher.robot_id}"

    def _goal(self, t: float, conceding: str, crossing: tuple[float, float]) -> None:
        """A goal for the opponent of ``conceding``, unless invalid (§7)."""
        scorer = other_team(conceding)
        foul_t = self._nonstop_foul_t.get(scorer)
        window = self._cfg.foul_invalidates_goal_s
        if foul_t is not None and window > 0.0 and t - foul_t <= window + _EPS_S:
            self._goal_line_out(t, -attack_sign(conceding), crossing, "invalid_goal",
                                f"goal for {scorer} invalid: {scorer} fouled "
                                f"{t - foul_t:.2f} s before; ", scorer)
            return
        self._goals[scorer] += 1
        toucher = self._last_touch
        robot_id = toucher.robot_id if toucher is not None and toucher.team == scorer else None
        detail = (f"{scorer} scores ({self._goals['blue']}:{self._goals['yellow']} "
                  f"blue:yellow), last touched by {self._toucher_text()}")
        self._record(GameEvent(t, "goal", scorer, robot_id, crossing[0], crossing[1], detail))
        target = self._cfg.early_termination_goals
        blue, yellow = self._goals["blue"], self._goals["yellow"]
        if target > 0 and max(blue, yellow) >= target and abs(blue - yellow) > 1:
            self._stage = Stage.POST_GAME
            self._clock_used_s, self._clock_run_from = self._half_s, None
            self._halt(t)
            return
        self._enter_stop(t, (0.0, 0.0), self._kickoff_command(conceding))

    def _goal_line_out(self, t: float, side_x: float, crossing: tuple[float, float],
                       kind: str, prefix: str = "", event_team: str | None = None) -> None:
        """Ball over the goal line at ``side_x`` (±1): goal kick or corner kick (§6.2).

        The event's team is the last toucher's, or ``event_team`` if given (the
        would-be scorer of an invalid goal); its robot is the last toucher if of
        that team.
        """
        field, cfg = self._field, self._cfg
        defending = "blue" if side_x < 0.0 else "yellow"
        attacking = other_team(defending)
        side_y = _sign(crossing[1])
        toucher = self._last_touch
        if toucher is None or toucher.team == attacking:
            kicker, what = defending, "goal kick"
            x = side_x * (field.half_length_m - cfg.goal_kick_distance_m)
        else:
            kicker, what = attacking, "corner kick"
            x = side_x * (field.half_length_m - cfg.line_clearance_m)
        y = side_y * (field.half_width_m - cfg.line_clearance_m)
        placement = self._valid_position(x, y)
        detail = (f"{prefix}over {defending}'s goal line, last touched by "
                  f"{self._toucher_text()} -> {what} for {kicker} at "
                  f"({placement[0]:.3f}, {placement[1]:.3f})")
        team = event_team if event_team is not None else (toucher.team if toucher else None)
        robot_id = toucher.robot_id if toucher is not None and toucher.team == team else None
        self._record(GameEvent(t, kind, team, robot_id, crossing[0], crossing[1], detail))
        self._enter_stop(t, placement, self._free_kick_command(kicker))

    def _touch_line_out(self, t: float, crossing: tuple[float, float]) -> None:
        """Ball over a touch line: throw-in for the opponent of the last toucher (§6.1.1)."""
        field, cfg = self._field, self._cfg
        hx = field.half_length_m - cfg.line_clearance_m
        x = _clamp(crossing[0], -hx, hx)
        y = _sign(crossing[1]) * (field.half_width_m - cfg.line_clearance_m)
        placement = self._valid_position(x, y)
        toucher = self._last_touch
        if toucher is None:
            pending, what = Command.FORCE_START, "FORCE_START"
        else:
            kicker = other_team(toucher.team)
            pending, what = self._free_kick_command(kicker), f"throw-in for {kicker}"
        detail = (f"over the touch line, last touched by {self._toucher_text()} -> {what} at "
                  f"({placement[0]:.3f}, {placement[1]:.3f})")
        self._record(GameEvent(t, "ball_out", toucher.team if toucher else None,
                               toucher.robot_id if toucher else None,
                               crossing[0], crossing[1], detail))
        self._enter_stop(t, placement, pending)

    # ------------------------------------------------------------------ fouls

    def _cooled_down(self, key: tuple[str, str, int, int], t: float) -> bool:
        last = self._foul_last_t.get(key)
        return last is None or t - last >= self._cfg.foul_cooldown_s - _EPS_S

    def _check_defense_area(self, t: float, ball: BallObservation | None) -> bool:
        """Defense-area fouls of the robots touching the ball (§8.4.1, §8.4.2); True if stopped."""
        cfg, field = self._cfg, self._field
        active: dict[tuple[str, str, int], bool] = {}
        stop_for: tuple[RobotObservation, str] | None = None
        for r in self._touching:
            opponent = other_team(r.team)
            defender = (r.robot_id != cfg.keeper_id
                        and _robot_entirely_inside(field, r.team, r.x_m, r.y_m,
                                                   cfg.robot_radius_m))
            attacker = _robot_gap_to_defense_area(field, opponent, r.x_m, r.y_m,
                                                  cfg.robot_radius_m) < 0.0
            for role, violating in (("defender", defender), ("attacker", attacker)):
                if not violating:
                    continue
                key = (role, r.team, r.robot_id)
                active[key] = True
                cool_key = ("defense_" + role, r.team, r.robot_id, -1)
                if key in self._defense_active or not self._cooled_down(cool_key, t):
                    continue
                self._foul_last_t[cool_key] = t
                if role == "defender":
                    detail = (f"multiple defenders: {r.team} {r.robot_id} (not the keeper) "
                              f"touched the ball entirely inside its own defense area")
                    if cfg.defender_foul_stops_play and stop_for is None:
                        stop_for = (r, detail)
                        continue
                else:
                    detail = (f"attacker touched ball in defense area: {r.team} {r.robot_id} "
                              f"touched the ball inside {opponent}'s defense area (non-stopping)")
                    self._nonstop_foul_t[r.team] = t
                self._record(GameEvent(t, "foul_defense_area", r.team, r.robot_id,
                                       r.x_m, r.y_m, detail))
        self._defense_active = active
        if stop_for is None:
            return False
        r, detail = stop_for
        bx, by = (ball.x_m, ball.y_m) if ball is not None else (r.x_m, r.y_m)
        placement = self._valid_position(bx, by)
        kicker = other_team(r.team)
        self._record(GameEvent(t, "foul_defense_area", r.team, r.robot_id, r.x_m, r.y_m,
                               f"{detail} -> free kick for {kicker} at "
                               f"({placement[0]:.3f}, {placement[1]:.3f})"))
        self._enter_stop(t, placement, self._free_kick_command(kicker))
        return True

    def _check_area_presence(self, t: float, robots: list[RobotObservation]) -> None:
        """Robots inside a defense area while the ball is in play; recorded only.

        Attacker: partly inside the opponent defense area (the extent of §8.4.2's
        "partially or fully inside"). Defender: a non-keeper entirely inside its
        own (§8.4.1, multiple defenders). One event per episode (the robot stays
        inside) and robot, not again within ``foul_cooldown_s``; an episode that
        begins while the robot touches the ball there is covered by the touch foul.
        """
        cfg, field = self._cfg, self._field
        active: dict[tuple[str, str, int], bool] = {}
        for r in robots:
            opponent = other_team(r.team)
            gap = _robot_gap_to_defense_area(field, opponent, r.x_m, r.y_m, cfg.robot_radius_m)
            checks = (
                ("attacker", gap < 0.0,
                 f"attacker in defense area: {r.team} {r.robot_id} partly inside {opponent}'s "
                 f"defense area ({-gap:.3f} m in) while the ball is in play (recorded only)"),
                ("defender", r.robot_id != cfg.keeper_id
                 and _robot_entirely_inside(field, r.team, r.x_m, r.y_m, cfg.robot_radius_m),
                 f"multiple defenders: {r.team} {r.robot_id} (not the keeper) entirely inside "
                 f"its own defense area while the ball is in play (recorded only)"),
            )
            for role, violating, detail in checks:
                if not violating:
                    continue
                key = (role, r.team, r.robot_id)
                active[key] = True
                cool_key = ("presence_" + role, r.team, r.robot_id, -1)
                if key in self._presence_active or not self._cooled_down(cool_key, t):
                    continue
                self._foul_last_t[cool_key] = t
                if key in self._defense_active:  # touching the ball there: that foul covers it
                    continue
                self._record(GameEvent(t, "foul_defense_area", r.team, r.robot_id,
                                       r.x_m, r.y_m, detail))
        self._presence_active = active

    def _check_too_close(self, t: float, ball: BallObservation | None,
                         robots: list[RobotObservation]) -> bool:
        """STOP and free kicks before the ball is in play: robots too close to the
        opponent defense area (§8.4.1); True if this stopped a free kick.

        A violation counts from ``stop_grace_s`` after the STOP began and must last
        ``stop_violation_persist_s``. An episode (a robot too close without a break)
        is recorded once, even across the STOP it causes; it ends when the robot
        keeps the distance or the ball enters play, and the same robot's next
        episode is not recorded within ``foul_cooldown_s``.
        When ``defense_distance_foul_stops_play``: in a free kick, STOP and a free
        kick for the other team at the valid position nearest the ball; in STOP,
        the pending restart becomes that free kick (placement unchanged), unless
        it is a kick-off, which stands (a half and a goal restart with one, §5.3.2).
        """
        cfg, field = self._cfg, self._field
        grace_end = self._t_stop + cfg.stop_grace_s
        for r in robots:
            opponent = other_team(r.team)
            key = (r.team, r.robot_id)
            gap = _robot_gap_to_defense_area(field, opponent, r.x_m, r.y_m, cfg.robot_radius_m)
            if gap >= cfg.defense_area_distance_m:
                self._close_since.pop(key, None)
                self._close_handled.pop(key, None)
                continue
            since = self._close_since.setdefault(key, t)
            if (key in self._close_handled
                    or t < max(since, grace_end) + cfg.stop_violation_persist_s - _EPS_S):
                continue
            self._close_handled[key] = True
            cool_key = ("defense_close", r.team, r.robot_id, -1)
            if not self._cooled_down(cool_key, t):
                continue
            self._foul_last_t[cool_key] = t
            what = "STOP" if self._command is Command.STOP else "the free kick"
            detail = (f"robot too close to opponent defense area: {r.team} {r.robot_id} "
                      f"{max(gap, 0.0):.3f} m from {opponent}'s defense area during {what} "
                      f"(minimum {cfg.defense_area_distance_m:g} m)")
            kicker = other_team(r.team)
            restart = self._free_kick_command(kicker)
            if not cfg.defense_distance_foul_stops_play:
                detail += " (recorded only)"
            elif self._command is not Command.STOP:
                bx, by = (ball.x_m, ball.y_m) if ball is not None else self._in_play_ref
                placement = self._valid_position(bx, by)
                self._record(GameEvent(t, "foul_defense_area", r.team, r.robot_id, r.x_m, r.y_m,
                                       f"{detail} -> STOP, free kick for {kicker} at "
                                       f"({placement[0]:.3f}, {placement[1]:.3f})"))
                self._enter_stop(t, placement, restart)
                return True
            elif self._pending in (Command.PREPARE_KICKOFF_BLUE, Command.PREPARE_KICKOFF_YELLOW):
                detail += " (the kick-off stands)"
            elif self._pending is not None:
                detail += f" -> free kick for {kicker}"
                self._pending = restart
            self._record(GameEvent(t, "foul_defense_area", r.team, r.robot_id,
                                   r.x_m, r.y_m, detail))
        return False

    def _check_crashes(self, t: float, robots: list[RobotObservation]) -> None:
        """Crashes between robots of different teams at the onset of contact (§8.4.2)."""
        cfg = self._cfg
        contact_distance = 2.0 * cfg.robot_radius_m + cfg.crash_contact_margin_m
        blues = [r for r in robots if r.team == "blue"]
        yellows = [r for r in robots if r.team == "yellow"]
        contacts: dict[tuple[int, int], bool] = {}
        for b in blues:
            for y in yellows:
                dx, dy = y.x_m - b.x_m, y.y_m - b.y_m
                d = math.hypot(dx, dy)
                if d > contact_distance or d == 0.0:
                    continue
                pair = (b.robot_id, y.robot_id)
                contacts[pair] = True
                if pair in self._contacts:
                    continue
                self._judge_crash(t, b, y, dx / d, dy / d)
        self._contacts = contacts

    def _judge_crash(self, t: float, blue: RobotObservation, yellow: RobotObservation,
                     nx: float, ny: float) -> None:
        cfg = self._cfg
        key = ("crash", "pair", blue.robot_id, yellow.robot_id)
        if not self._cooled_down(key, t):
            return
        # velocities just before the impact: the previous frame's, if seen
        b = self._robots_prev.get(("blue", blue.robot_id), blue)
        y = self._robots_prev.get(("yellow", yellow.robot_id), yellow)
        projected = abs((b.vx_mps - y.vx_mps) * nx + (b.vy_mps - y.vy_mps) * ny)
        if projected <= cfg.crash_speed_mps:
            return
        self._foul_last_t[key] = t
        speed_b, speed_y = math.hypot(b.vx_mps, b.vy_mps), math.hypot(y.vx_mps, y.vy_mps)
        mx, my = 0.5 * (blue.x_m + yellow.x_m), 0.5 * (blue.y_m + yellow.y_m)
        if abs(speed_b - speed_y) < cfg.crash_drawn_speed_difference_mps:
            culprits = [(blue, yellow), (yellow, blue)]
            how = "drawn crash"
        elif speed_b > speed_y:
            culprits, how = [(blue, yellow)], "crash"
        else:
            culprits, how = [(yellow, blue)], "crash"
        for culprit, victim in culprits:
            self._nonstop_foul_t[culprit.team] = t
            self._record(GameEvent(
                t, "foul_crash", culprit.team, culprit.robot_id, mx, my,
                f"{how}: {culprit.team} {culprit.robot_id} into {victim.team} "
                f"{victim.robot_id}, {projected:.2f} m/s relative along the centre line "
                f"(speeds blue {speed_b:.2f}, yellow {speed_y:.2f} m/s)"))
