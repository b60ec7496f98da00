"""The game controller's logic and an automatic referee, from observations only.

:class:`Referee` is called once per camera frame with the :class:`WorldState`
the team AIs see and answers with a :class:`RefereeState` (stage, command,
score, ball placement); what it noticed is kept as :class:`GameEvent` records.
It reads time only from ``WorldState.t_s``, holds no randomness and never
sees the simulator, so the same frames give the same output, bit for bit.

Layout: :mod:`.engine` (the :class:`Referee` that runs the rest, in priority
order) · :mod:`.game_controller` (stages, commands, the half's clock,
restarts, ball placement, kick-off and free-kick flow) · one detector per rule
family: :mod:`.ball_left` (goal, ball out) · :mod:`.touches` · :mod:`.defense_area`
· :mod:`.stop_fouls` (STOP distance and speed) · :mod:`.crash` ·
:mod:`.no_progress`; :mod:`.config`, :mod:`.placement`, :mod:`.verdict`.

Imports: :mod:`robot_ctrl`, :mod:`vision.field` (the league's facts) and
:mod:`strategy.types`; never :mod:`sim2d` or :mod:`experiments` (DESIGN.md §8).

Rules (SSL rules 2024, release 2024-05-22; every figure, the match flow, what
departs from the rules and what is not implemented: docs/referee.md):

=============================================  ==============================  ============
what                                           figure                          rule
=============================================  ==============================  ============
half / half-time break                         300 s / 300 s (we: 5 s)         §4.4.1
early end of the match                         10 goals, lead > 1              §4.4.3
STOP: robot speed, distance to the ball        < 1.5 m/s, ≥ 0.5 m              §5.1.1
ball placed: within / not before STOP          0.15 m / 2 s                    §5.2
valid free-kick position: lines / def. areas   ≥ 0.2 m / ≥ 1 m                 §5.3.3
ball in play after a restart moved             0.05 m                          §5.4, §8.2
kick-off / free kick not taken                 10 s / 10 s B, 5 s A            §5.4, App. D
throw-in, goal kick, corner kick spots         0.2 m, 1 m, 0.2 m               §6.1.1, §6.2
goal (fully between the posts); invalid after
    a non-stopping foul of the scorer          2 s                             §7
no progress in running play                    10 s B, 5 s A                   §8.1, App. D
defense area, lines included                   robot's nearest side            §2.1.3
multiple defenders (touch; stay)               stops play; recorded            §8.4.1
attacker in the defense area (touch; stay)     non-stopping; recorded          §8.4.2
robot to the opponent defense area in STOP /
    free kicks                                 ≥ 0.2 m, stops play             §8.4.1
crash: |Δv · n| > 1.5 m/s; drawn < 0.3 m/s     non-stopping                    §8.4.2
stop fouls: grace, once per robot and STOP     2 s                             §8.4.3
=============================================  ==============================  ============
"""

from strategy.referee.config import RefereeConfig
from strategy.referee.engine import Referee
from strategy.referee.placement import free_kick_position

__all__ = ["Referee", "RefereeConfig", "free_kick_position"]
