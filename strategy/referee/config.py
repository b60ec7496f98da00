"""Every threshold of the automatic referee, in one frozen dataclass (SI units).

:class:`RefereeConfig` is what callers build (Division B defaults,
:meth:`RefereeConfig.division_a`); the game controller and each detector take
their own slice of it. The figures and their rule numbers: docs/referee.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from vision.field import BALL_RADIUS_M, MAX_ROBOT_RADIUS_M, TEAMS


@dataclass(frozen=True, slots=True)
class RefereeConfig:
    """Every threshold of the :class:`Referee` (SI units; defaults: Division B).

    Rule numbers refer to the SSL rules 2024 (the table in :mod:`strategy.referee`).
    Each detector takes its slice (``XxxConfig.from_config``).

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
    robot_radius_m: float = MAX_ROBOT_RADIUS_M
    ball_radius_m: float = BALL_RADIUS_M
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
