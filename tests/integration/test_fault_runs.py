"""Reliability: the heading error each estimator keeps under injected faults.

Every scenario runs a robot on the Division B field with the default
(as-built, imperfect) robot and default sensors, injects one fault
(:mod:`sim2d.sensors.faults`), and measures from simulator truth:

* ``err(t) = wrap(θ_true − θ_target)`` at every control period (140 Hz), °;
* **during**: max |err| over the fault's window (a turn's own transient,
  ``settle_s`` after the turn command, left out; for an instant push the
  first 0.5 s after it);
* **after**: max |err| from the end of that window to the end of the run;
* **recovery**: time from the end of the window until the run stays within
  0.5° of its fault-free **twin** — the same world, snapshot just before the
  fault starts and run on without it (same seed, same sensor noise, same
  commands) — for the rest of the run; ``inf`` if it never does.

The bounds are what was measured over seeds 0–5 (worst value, spread in
each test's docstring) plus a margin: 0.5° or 25 % of the worst, whichever
is larger, for angles (the seed-to-seed spread is of that order); 0.5 s or
25 % for recovery times. The default tier runs seed 0 of every case (each
case costs well under a second); the ``claims`` tier runs all six seeds.
``python -m tests.integration.test_fault_runs`` prints the measurement
table of docs/faults.md.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pytest

from robot_ctrl import ControllerConfig, EstimatorConfig, MotionCommand, wrap
from sim2d import Field, World
from sim2d.clock import ticks_for
from sim2d.sensors import CameraFrameLoss, Fault

DEG = math.pi / 180.0
SEEDS = tuple(range(6))
MODES = ("encoder", "fusion", "kalman")
BAND_DEG = 0.5
FULL_SCALE_RAD_S = 120.0 * DEG  # a gyro range below the robot's 229 °/s turn rate
KNOWS_RANGE = ControllerConfig(estimator=EstimatorConfig(gyro_range_rad_s=FULL_SCALE_RAD_S))


@dataclass(frozen=True)
class Case:
    """A scenario: a robot holding (or turning to) a heading, optionally driving, one fault.

    ``shove`` replaces the fault by a second robot driving into this one.
    ``reference_config`` makes the twin a separate fault-free world of that
    configuration instead of the snapshot (when the configuration is itself
    part of what is compared).
    """

    name: str
    scenario: str
    faults: tuple[Fault, ...]
    duration_s: float
    vy_mps: float = 0.0
    x0_m: float = 0.0
    turn_at_s: float | None = None
    turn_to_rad: float = 0.0
    settle_s: float = 0.0
    during_s: float | None = None
    config: ControllerConfig | None = None
    reference_config: ControllerConfig | None = None
    shove: bool = False
    modes: tuple[str, ...] = MODES


@dataclass(frozen=True)
class Result:
    """What one run measured (degrees, seconds) and the two worlds."""

    during_deg: float
    after_deg: float
    recovery_s: float
    twin_deg: float
    final_excess_deg: float
    world: World = field(repr=False)
    twin: World = field(repr=False)


CASES: dict[str, Case] = {c.name: c for c in (
    Case("compass_dead", "drive 0.2 m/s, hold 0°; compass dead 4–14 s; run 22 s",
         (Fault.compass_dead(4.0, 10.0),), 22.0, vy_mps=0.2, x0_m=-3.0,
         modes=("fusion", "kalman")),
    Case("gyro_saturation", "turn 180° at 1.5 s (229 °/s); gyro clipped at 120 °/s 1–5 s; "
         "estimator believes ±300 °/s", (Fault.gyro_saturation(1.0, 4.0, FULL_SCALE_RAD_S),),
         10.0, turn_at_s=1.5, turn_to_rad=math.pi, settle_s=2.5, modes=("fusion", "kalman")),
    Case("gyro_saturation_known", "as gyro_saturation, estimator configured with the 120 °/s "
         "range (drops readings at the rail); twin: default robot, no fault",
         (Fault.gyro_saturation(1.0, 4.0, FULL_SCALE_RAD_S),), 10.0, turn_at_s=1.5,
         turn_to_rad=math.pi, settle_s=2.5, config=KNOWS_RANGE,
         reference_config=ControllerConfig(), modes=("fusion", "kalman")),
    Case("encoder_stuck", "drive 0.3 m/s, hold 0°; wheel 0 encoder frozen 2–4 s; run 8 s",
         (Fault.encoder_stuck(2.0, 2.0, wheel=0),), 8.0, vy_mps=0.3, x0_m=-1.8),
    Case("encoder_stuck_standing", "stand, hold 0°; wheel 0 encoder frozen 2–4 s; run 6 s",
         (Fault.encoder_stuck(2.0, 2.0, wheel=0),), 6.0),
    Case("encoder_glitch", "drive 0.3 m/s, hold 0°; wheel 1 ±0.5 m/s spikes, p = 0.1 per "
         "period, 2–4 s; run 8 s",
         (Fault.encoder_glitch(2.0, 2.0, wheel=1, spike_mps=0.5, probability=0.1),), 8.0,
         vy_mps=0.3, x0_m=-1.8),
    Case("radio_loss", "drive 0.3 m/s, hold 0°; no commands 3.0–3.5 s; run 7 s",
         (Fault.radio_loss(3.0, 0.5),), 7.0, vy_mps=0.3, x0_m=-1.8),
    Case("push", "stand, hold 0°; 0.6 N·s sideways impulse, 6 cm lever arm (Δω = 4.4 rad/s) "
         "at 2 s; run 6 s", (Fault.push(2.0, 0.6, math.pi / 2, offset_m=0.06),), 6.0,
         during_s=0.5),
    Case("shove", "stand, hold 0°; a robot drives into its side at 1 m/s, 5 cm off centre, "
         "at ≈ 3.8 s, pushing until 4.6 s; run 8 s", (), 8.0, during_s=0.8, shove=True),
)}

INF = math.inf
# (case, mode) → bounds on (during °, after °, recovery s, |final excess over the twin| °):
# the worst measured over SEEDS plus the margin of the module docstring (the measured
# values are in each test's docstring). Recovery INF: some seed does not come back within
# 0.5° of its twin by the end of the run; the final-excess bound then says how far off it
# stays.
BOUNDS: dict[tuple[str, str], tuple[float, float, float, float]] = {
    ("compass_dead", "fusion"): (7.4, 7.4, 2.4, 0.5),
    ("compass_dead", "kalman"): (7.1, 7.1, 9.8, 1.0),
    ("gyro_saturation", "fusion"): (34.0, 8.5, 5.9, 1.0),
    ("gyro_saturation", "kalman"): (172.0, 120.5, INF, 1.3),
    ("gyro_saturation_known", "fusion"): (3.0, 2.4, 0.5, 0.5),
    ("gyro_saturation_known", "kalman"): (6.7, 6.6, INF, 6.4),
    ("encoder_stuck", "encoder"): (180.0, 107.0, INF, 102.5),
    ("encoder_stuck", "fusion"): (127.5, 129.5, INF, 2.6),
    ("encoder_stuck", "kalman"): (107.5, 108.0, INF, 5.1),
    # Standing, the frozen reading is the true one (0 m/s): nothing happens. Measured
    # during / after: encoder 0.00 / 0.00°, fusion 0.27–2.14 / 0.33–2.14° (its
    # compass-deviation error, as the twin's), kalman 0.00 / 0.00°; recovery 0 s.
    # Checked in the claims tier only.
    ("encoder_stuck_standing", "encoder"): (0.5, 0.5, 0.5, 0.5),
    ("encoder_stuck_standing", "fusion"): (2.7, 2.7, 0.5, 0.5),
    ("encoder_stuck_standing", "kalman"): (0.5, 0.5, 0.5, 0.5),
    ("encoder_glitch", "encoder"): (8.3, 9.2, INF, 9.5),
    ("encoder_glitch", "fusion"): (4.3, 4.0, INF, 2.1),
    ("encoder_glitch", "kalman"): (2.9, 4.1, INF, 1.6),
    ("radio_loss", "encoder"): (4.2, 8.5, 0.5, 0.8),
    ("radio_loss", "fusion"): (3.1, 3.7, 0.5, 0.5),
    ("radio_loss", "kalman"): (1.9, 2.7, INF, 1.3),
    ("push", "encoder"): (5.7, 2.8, INF, 2.8),
    ("push", "fusion"): (7.8, 2.9, 0.5, 0.8),
    ("push", "kalman"): (5.5, 1.0, 0.5, 1.0),
    ("shove", "encoder"): (43.7, 92.0, INF, 90.5),
    ("shove", "fusion"): (15.9, 16.0, 3.6, 0.9),
    ("shove", "kalman"): (15.0, 13.2, 1.1, 0.9),
}


# ------------------------------------------------------------------ the runner


def _shove_start_tick() -> int:
    return ticks_for(3.0)


def run_case(case: Case, mode: str, seed: int) -> Result:
    """Run ``case`` with estimator ``mode`` and ``seed``; measure it (module docstring)."""
    w = World(Field.division_b(), seed=seed)
    w.add_robot("blue", 0, case.x0_m, 0.0, 0.0, mode=mode, config=case.config)
    if case.shove:
        w.add_robot("yellow", 0, case.x0_m + 0.05, -0.8, math.pi / 2, mode="kalman")
    events: list[tuple[int, str, MotionCommand]] = [
        (0, "blue", MotionCommand(0.0, case.vy_mps, 0.0))]
    if case.turn_at_s is not None:
        events.append((ticks_for(case.turn_at_s), "blue",
                       MotionCommand(0.0, case.vy_mps, case.turn_to_rad, heading_unwrapped=True)))
    if case.shove:
        # Yellow waits, drives at 1 m/s from 3 s, hits at ≈ 3.8 s, backs off at 4.6 s.
        events += [(0, "yellow", MotionCommand(0.0, 0.0, math.pi / 2)),
                   (_shove_start_tick(), "yellow", MotionCommand(0.0, 1.0, math.pi / 2)),
                   (ticks_for(4.6), "yellow", MotionCommand(0.0, -0.5, math.pi / 2)),
                   (ticks_for(5.1), "yellow", MotionCommand(0.0, 0.0, math.pi / 2))]
        start_tick = ticks_for(3.4)  # yellow ≈ 0.4 m short of contact: the twin can stop it
        end_tick = start_tick
    else:
        start_tick = min(f.start_tick for f in case.faults)
        end_tick = max((f.end_tick for f in case.faults if f.end_tick is not None),
                       default=start_tick)
    events.sort(key=lambda e: e[0])

    def drive(world: World, until: int, skip: Callable[[int, str], bool] = lambda k, t: False
              ) -> None:
        for tick, team, cmd in events:
            if world.tick <= tick < until and not skip(tick, team):
                world.run_until(tick)
                world.command(team, 0, cmd)
        world.run_until(until)

    total = ticks_for(case.duration_s)
    if case.reference_config is not None:
        twin = World(Field.division_b(), seed=seed)
        twin.add_robot("blue", 0, case.x0_m, 0.0, 0.0, mode=mode, config=case.reference_config)
        drive(twin, total)
        for f in case.faults:
            w.inject_fault("blue", 0, f)
        drive(w, total)
    else:
        drive(w, start_tick)
        twin = World.restore(w.snapshot())
        for f in case.faults:
            w.inject_fault("blue", 0, f)
        drive(w, total)
        if case.shove:  # the twin's yellow robot stops short of blue
            twin.command("yellow", 0, MotionCommand(0.0, 0.0, math.pi / 2))
            drive(twin, total, skip=lambda k, team: team == "yellow")
        else:
            drive(twin, total)

    def errors(world: World) -> tuple[np.ndarray, np.ndarray]:
        log = world.robot_log("blue", 0)
        target = np.where((case.turn_at_s is not None) & (log.tick >= ticks_for(
            case.turn_at_s or 0.0)), case.turn_to_rad, 0.0)
        e = np.array([wrap(a - b) for a, b in zip(log.theta_unwrapped_rad, target,
                                                  strict=True)])
        return log.tick, np.degrees(e)

    tick, err = errors(w)
    _, err_twin = errors(twin)
    excess = np.degrees(np.array([wrap(math.radians(a - b)) for a, b in zip(err, err_twin,
                                                                             strict=True)]))
    first = start_tick + ticks_for(case.settle_s)
    if case.during_s is not None:  # an instant event: the push, or the first contact
        first = start_tick
        if case.shove:
            first = next(e.tick for e in w.events
                         if e.kind == "collision" and {e.body_a, e.body_b} == {"blue/0",
                                                                             "yellow/0"})
        end_tick = first + ticks_for(case.during_s)
    during = (tick >= first) & (tick < end_tick)
    after = tick >= end_tick
    out = np.nonzero((np.abs(excess) > BAND_DEG) & after)[0]
    if out.size == 0:
        recovery = 0.0
    elif out[-1] == len(err) - 1:
        recovery = math.inf
    else:
        recovery = float((tick[out[-1] + 1] - end_tick) / 840)
    return Result(float(np.max(np.abs(err[during]))), float(np.max(np.abs(err[after]))),
                  recovery, float(np.max(np.abs(err_twin[during | after]))),
                  float(excess[-1]), w, twin)


def _check(name: str, mode: str, seeds: tuple[int, ...] = (0,)) -> list[Result]:
    during_max, after_max, recovery_max, excess_max = BOUNDS[(name, mode)]
    results = []
    for seed in seeds:
        r = run_case(CASES[name], mode, seed)
        label = f"{name}/{mode}/seed {seed}: {r}"
        assert r.during_deg <= during_max, label
        assert r.after_deg <= after_max, label
        assert r.recovery_s <= recovery_max, label
        assert abs(r.final_excess_deg) <= excess_max, label
        results.append(r)
    return results


# ------------------------------------------------------------------ the faults


@pytest.mark.parametrize("mode", ["fusion", "kalman"])
def test_compass_dead(mode):
    """Compass dead for 10 s while driving straight at 0.2 m/s (seeds 0–5).

    The encoder estimator reads no compass (not run). Measured, max |err|
    during / after, recovery to within 0.5° of the twin:

    * fusion: during 0.44–5.90° (worst 5.90, the twin's own error reaches
      4.0° on that seed), after 0.43–5.91°, recovery 0.21–1.85 s (the
      complementary filter's K = 1/s pulls the drift back);
    * kalman: during 0.19–5.67°, after 0.37–5.67°, recovery 0–7.84 s: it
      weights each compass reading as sharing its deviation over 10 s
      (``compass_deviation_correlation_s``), so a drift gathered while the
      compass was away comes back slowly; |final excess| ≤ 0.49°.
    """
    _check("compass_dead", mode)


@pytest.mark.parametrize("mode", ["fusion", "kalman"])
def test_gyro_saturation(mode):
    """A 180° turn at 229 °/s with the gyro clipped at 120 °/s, the estimator believing
    ±300 °/s (so the clipped readings look valid). Seeds 0–5, "during" from 2.5 s after
    the turn command to the end of the fault (1–5 s).

    * fusion: during 24.9–27.2° (the fused rate is 92 % the clipped gyro),
      after 3.5–6.8°, recovery 1.5–4.7 s;
    * kalman: during 133.6–137.5°, after 89.8–96.2°, recovery 2.1 s to
      never (seed 3 ends 0.82° off): it trusts the gyro, gates the
      disagreeing encoders as slip and, once the heading is far off, the
      compass as an outlier, until 40 gated readings (2 s) force a
      re-acquisition. The worst estimator under this fault; not tuned here.
    """
    _check("gyro_saturation", mode)


@pytest.mark.parametrize("mode", ["fusion", "kalman"])
def test_gyro_saturation_known(mode):
    """As test_gyro_saturation with the estimator configured with the 120 °/s range:
    readings at the rail are dropped and the encoders carry the turn. The twin is the
    default robot without the fault (seeds 0–5).

    * fusion: during 1.15–2.41°, after 0.25–1.89°, recovery 0 s (within
      0.5° of the default robot all along);
    * kalman: during 3.10–5.32°, after 2.84–5.24°, never within 0.5° of the
      default robot in the 5 s after the fault: the encoder scale error of
      the turn (≈ 3 % of 180°) stays, |final excess| 2.15–5.09° — its slow
      compass weighting again.
    """
    _check("gyro_saturation_known", mode)


@pytest.mark.parametrize("mode", MODES)
def test_encoder_stuck(mode):
    """Wheel 0's encoder frozen for 2 s while driving at 0.3 m/s (seeds 0–5).

    A finding: the wheel's speed loop sees 0 m/s, its integrator winds up
    and the wheel runs away (≈ −2.1 m/s against a −0.26 m/s setpoint, 7 V),
    so the robot turns hard whatever the estimator — robot_ctrl has no
    encoder plausibility check.

    * encoder: during 179.3–180.0° (it spins), after 20–86°, never
      recovers (|final excess| 18–82°);
    * fusion: during 84–102°, after 50–104°, recovery 3.3 s to never,
      |final excess| ≤ 2.05° 4 s after the fault;
    * kalman: during 58–86°, after 14–86°, recovery 0.84 s to never,
      |final excess| ≤ 4.07°.
    """
    _check("encoder_stuck", mode)


@pytest.mark.parametrize("mode", MODES)
def test_encoder_glitch(mode):
    """Wheel 1 spikes of ±0.5 m/s in 10 % of the periods for 2 s, driving at 0.3 m/s
    (seeds 0–5).

    * encoder: during 1.1–6.6°, after 2.0–7.4°, the spikes' random walk
      stays in the heading (|final excess| 0.24–7.58°, recovery never on
      4 seeds);
    * fusion: during 0.8–3.4°, after 0.6–3.2°, recovery 0–0.04 s except
      seed 4, 1.58° off to the end — a finding: the spikes leave the four
      wheel integrators of the over-actuated drive fighting each other
      (3.7 A instead of 0.75 A at the same wheel speeds) and the motor
      current deflects the compass (≈ 0.57°/A);
    * kalman: during 0.8–2.3°, after 0.6–3.2°, recovery 0–0.12 s except
      seed 4 (1.05° off, the same wheel fight).
    """
    _check("encoder_glitch", mode)


@pytest.mark.parametrize("mode", MODES)
def test_radio_loss(mode):
    """No command for 0.5 s while driving at 0.3 m/s (seeds 0–5). The watchdog of
    robot_ctrl/runtime.py: the last command stays in force for 0.25 s, then the robot
    stops translating and holds the heading it believes; when commands come back it
    drives on. Heading error during / after, recovery:

    * encoder 0.64–3.35 / 1.29–6.80°, 0 s (its own drift, as the twin's);
    * fusion 0.17–2.45 / 0.21–2.94°, 0 s;
    * kalman 0.08–1.42 / 0.36–2.12°, 0 s except seed 3 (0.76° off to the end).
    """
    (r,) = _check("radio_loss", mode)
    _check_watchdog(r)


def _check_watchdog(r: Result) -> None:
    """What robot_ctrl.runtime.ControlLoop documents, seen in the radio_loss run's log.

    Measured over seeds 0–5 and the three modes: ≥ 0.302 m/s until the stop,
    ≤ 0.0204 m/s once stopped (the wheel loops overshoot the stop slightly),
    within 0.013 m/s of 0.3 m/s from 0.4 s after the radio is back.
    """
    log = r.world.robot_log("blue", 0)
    t = log.t_s
    speed = np.hypot(log.true_body_velocity[:, 0], log.true_body_velocity[:, 1])
    stopped = (log.command[:, 1] == 0.0) & (t < 3.6)
    t_stop = t[stopped]
    # the last command came at 3.0 − 1/140 s; stopped once more than 0.25 s had passed
    assert t_stop[0] == pytest.approx(3.0 - 1 / 140 + 0.25, abs=1.01 / 140)
    assert t_stop[-1] == pytest.approx(3.5 - 1 / 140)
    assert np.all(log.command[stopped, 0] == 0.0)
    first = int(np.argmax(stopped))
    assert np.all(log.command[stopped, 2] == log.estimate_rad[first - 1])  # believed heading
    assert np.all(speed[(t > 2.5) & (t < t_stop[0])] > 0.28)  # kept driving meanwhile
    assert np.all(speed[(t > t_stop[0] + 0.15) & (t < 3.5)] < 0.03)  # 3 m/s² to a stop
    assert np.all(np.abs(speed[(t > 3.5 + 0.4) & (t < 4.5)] - 0.3) < 0.025)  # and on again


@pytest.mark.parametrize("mode", MODES)
def test_push(mode):
    """A 0.6 N·s sideways impulse 6 cm off centre on a robot standing at 0° (Δv =
    0.24 m/s, Δω = 4.4 rad/s); "during" is the first 0.5 s (seeds 0–5).

    * every mode is knocked 4.3–4.5° (fusion 2.7–6.2°, on its compass error);
    * encoder: after 2.12–2.18°, never recovers — the wheels slipped and the
      encoders cannot see it (the paper's first weakness);
    * fusion: after 0.39–2.31° (the twin's own error), recovery 0 s;
    * kalman: after 0.22–0.43°, recovery 0 s.
    """
    (r,) = _check("push", mode)
    if mode == "encoder":
        assert abs(r.final_excess_deg) > 1.7  # the slip stays: 2.12–2.18° measured


@pytest.mark.parametrize("mode", MODES)
def test_shove(mode):
    """A second robot drives into this one's side at 1 m/s, 5 cm off centre, and keeps
    pushing for 0.8 s (first contact impulse ≈ 1.2 N·s); seeds 0–5.

    * encoder: during 30.8–35.0°, after 67.6–73.4°, never recovers
      (|final excess| 66–72°): the slip is invisible to it;
    * fusion: during 10.6–12.7°, after 10.8–12.7°, recovery 0.58–2.82 s;
    * kalman: during 8.9–12.0°, after 9.4–10.6°, recovery 0.56–0.61 s.
    """
    (r,) = _check("shove", mode)
    if mode == "encoder":
        assert abs(r.final_excess_deg) > 50.0  # 66–72° measured


def test_camera_frame_loss_the_rig_keeps_measuring_and_reports_the_loss():
    """20 % of the overhead camera's frames lost (seeded) while a robot drives at
    0.3 m/s and turns 90°; the vision rig measures through the loss.

    Measured over seeds 0–5 (2 s, 120 frames): 16–29 frames lost (13–24 %),
    every delivered frame detected; vision − truth RMS 0.14–0.15 mm and
    0.066–0.081°, the same as without loss (0.14–0.15 mm, 0.068–0.084°).
    The robot's heading control never sees the camera: its heading is the
    same with or without the loss. Bounds: the binomial 99.9 % range of the
    loss count, and vision's own 2 mm / 0.5° (tests/vision/test_end_to_end.py).
    """
    from experiments.rig import VisionRig

    w = World(Field.lab(), seed=0)
    w.add_robot("blue", 0, -1.0, 0.0, 0.0, mode="fusion")
    rig = VisionRig(w, seed=0)
    assert rig.recorder is not None
    loss = CameraFrameLoss(w, [Fault.camera_frame_loss(0.0, math.inf, 0.2)],
                           rig.recorder.on_frame, seed=0)
    rig.recorder.on_frame = loss
    w.command("blue", 0, MotionCommand(0.0, 0.3, 0.0))
    w.run_for(0.5)
    w.command("blue", 0, MotionCommand(0.0, 0.3, math.pi / 2))
    m = rig.measure("blue", 0, 2.0)
    assert rig.recorder.frames == 120 == loss.delivered + loss.dropped
    assert 10 <= loss.dropped <= 40  # Binomial(120, 0.2): mean 24, σ 4.4
    assert loss.loss_fraction == loss.dropped / 120
    assert m.frames == loss.delivered and m.detected == m.frames
    assert m.position_rms_m < 0.002 and m.heading_rms_rad < 0.5 * DEG
    assert abs(wrap(m.theta_rad - m.truth_theta_rad)) < 0.5 * DEG


@pytest.mark.claims
@pytest.mark.parametrize(("name", "mode"), sorted(BOUNDS))
def test_bounds_hold_over_six_seeds(name, mode):
    """Every bound above, on every seed it was measured on (0–5)."""
    results = _check(name, mode, SEEDS)
    if (name, mode) == ("push", "encoder"):
        assert all(abs(r.final_excess_deg) > 1.7 for r in results)
    if (name, mode) == ("shove", "encoder"):
        assert all(abs(r.final_excess_deg) > 50.0 for r in results)
    if name == "radio_loss":
        for r in results:
            _check_watchdog(r)


# ------------------------------------------------------------------ table


def table(seeds: tuple[int, ...] = SEEDS) -> str:
    """The markdown table of docs/faults.md: worst and range over ``seeds``."""
    lines = ["| fault | scenario | mode | max heading error during / after, ° (worst; range) "
             "| fault-free twin, ° | recovery, s (worst; range) | offset left at the end, ° "
             "| test |",
             "|---|---|---|---|---|---|---|---|"]

    def span(values: list[float]) -> str:
        return f"{min(values):.2f}–{max(values):.2f}"

    for case in CASES.values():
        for mode in case.modes:
            rs = [run_case(case, mode, s) for s in seeds]
            d = [r.during_deg for r in rs]
            a = [r.after_deg for r in rs]
            rec = [r.recovery_s for r in rs]
            off = [abs(r.final_excess_deg) for r in rs]
            twin = [r.twin_deg for r in rs]
            never = sum(math.isinf(x) for x in rec)
            back = [x for x in rec if not math.isinf(x)]
            recovery = (f"{max(back):.2f} ({span(back)})" if not never else
                        f"never on {never} of {len(rs)}" + (f" (others {span(back)})"
                                                             if back else ""))
            fast = "" if case.name == "encoder_stuck_standing" else (
                f"`test_{case.name}[{mode}]`, ")
            lines.append(
                f"| {case.name} | {case.scenario} | {mode} | {max(d):.2f} / {max(a):.2f} "
                f"({span(d)}; {span(a)}) | {max(twin):.2f} | {recovery} | {span(off)} | "
                f"{fast}`test_bounds_hold_over_six_seeds[{case.name}-{mode}]` |")
            print(lines[-1], file=sys.stderr, flush=True)
    return "\n".join(lines)


if __name__ == "__main__":
    print(table())
