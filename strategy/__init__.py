"""The team AI, the part that would run beside a real field.

It consumes what a real team gets — a :class:`~strategy.types.WorldState`
per camera frame (robots and ball as seen) and the referee's
:class:`~strategy.types.RefereeState` — and produces one
:class:`~strategy.types.RobotAction` per robot (a ``robot_ctrl``
``MotionCommand`` plus kicker and dribbler). Modules: ``types`` (those
boundaries and :class:`~strategy.types.RobotShape`, the team's own robot),
``worldmodel`` (filters on observations), ``trajectory``, ``navigation``,
``skills``, ``legality`` (where a robot may go), ``roles``, ``plays``, ``team``
and ``referee`` (the automatic
referee's stage machine and rule detectors).

What it may import (DESIGN.md §8): ``robot_ctrl``, ``vision`` (``vision.field``
holds the league's facts: field, goals, ball radius, teams) and ``sslproto``;
never the simulator or the harness. Its robot's shape and the strategy period
arrive as configuration (:class:`~strategy.navigation.NavConfig`), filled by
whoever runs the team — in simulated matches ``experiments``, from the
simulator's robot and clock.
"""
