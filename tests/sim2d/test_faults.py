"""Fault injection: the Fault description, its checks, the injector, and the world's use of it.

The heading-error bounds under each fault are in tests/integration/test_fault_runs.py.
"""

import math

import numpy as np
import pytest

from robot_ctrl import MotionCommand, SensorSample
from sim2d import Field, World
from sim2d.clock import CONTROL_PERIOD_TICKS, Periodic
from sim2d.sensors import FAULT_KINDS, CameraFrameLoss, Fault, FaultInjector

DEG = math.pi / 180.0
SAMPLE = SensorSample((0.1, -0.2, 0.3, -0.4), 1.0, 0.5)


def _world(seed=1, mode="fusion", **kw):
    w = World(Field.lab(), seed=seed)
    w.add_robot("blue", 0, 0.0, 0.0, 0.0, mode=mode, **kw)
    return w


def _injector(*faults, seed=0):
    inj = FaultInjector(4, Periodic(CONTROL_PERIOD_TICKS), seed, (0, 0), 0.09)
    for f in faults:
        inj.add(f)
    return inj


# ------------------------------------------------------------------ the description


@pytest.mark.parametrize(("make", "field"), [
    (lambda: Fault("melt", 0.0, 1.0), "kind"),
    (lambda: Fault.compass_dead(-1.0, 1.0), "start_s"),
    (lambda: Fault.compass_dead(math.nan, 1.0), "start_s"),
    (lambda: Fault.compass_dead(0.0, 0.0), "duration_s"),
    (lambda: Fault.compass_dead(0.0, math.nan), "duration_s"),
    (lambda: Fault.radio_loss(0.0, -0.5), "duration_s"),
    (lambda: Fault.push(0.0, 0.5, 0.0, duration_s=math.inf), "duration_s"),
    (lambda: Fault("compass_dead", 0.0, 1.0, wheel=0), "wheel"),
    (lambda: Fault("radio_loss", 0.0, 1.0, magnitude=1.0), "magnitude"),
    (lambda: Fault("encoder_stuck", 0.0, 1.0, wheel=0, probability=0.5), "probability"),
    (lambda: Fault("gyro_saturation", 0.0, 1.0, magnitude=1.0, offset_m=0.01), "offset_m"),
    (lambda: Fault.encoder_stuck(0.0, 1.0, wheel=-1), "wheel"),
    (lambda: Fault.encoder_stuck(0.0, 1.0, wheel=True), "wheel"),
    (lambda: Fault("encoder_stuck", 0.0, 1.0), "wheel"),
    (lambda: Fault.gyro_saturation(0.0, 1.0, 0.0), "magnitude"),
    (lambda: Fault.gyro_saturation(0.0, 1.0, math.inf), "magnitude"),
    (lambda: Fault.encoder_glitch(0.0, 1.0, 0, spike_mps=-0.5, probability=0.1), "magnitude"),
    (lambda: Fault.encoder_glitch(0.0, 1.0, 0, spike_mps=0.5, probability=0.0), "probability"),
    (lambda: Fault.encoder_glitch(0.0, 1.0, 0, spike_mps=0.5, probability=1.5), "probability"),
    (lambda: Fault.push(0.0, 0.0, 0.0), "magnitude"),
    (lambda: Fault.push(0.0, 0.5, math.nan), "direction_rad"),
    (lambda: Fault.push(0.0, 0.5, 0.0, offset_m=math.inf), "offset_m"),
    (lambda: Fault.camera_frame_loss(0.0, 1.0, 0.0), "probability"),
])
def test_bad_parameters_raise_naming_the_field(make, field):
    with pytest.raises(ValueError, match=rf"^{field}:"):
        make()


def test_every_kind_has_a_constructor_and_the_window_is_in_ticks():
    faults = [Fault.compass_dead(1.0, 10.0), Fault.gyro_saturation(1.0, 10.0, 2.0),
              Fault.encoder_stuck(1.0, 10.0, 2), Fault.encoder_glitch(1.0, 10.0, 1, 0.5, 0.1),
              Fault.radio_loss(1.0, 10.0), Fault.push(1.0, 0.5, 0.0, 0.02, duration_s=10.0),
              Fault.camera_frame_loss(1.0, 10.0, 0.2)]
    assert tuple(f.kind for f in faults) == FAULT_KINDS
    f = Fault.radio_loss(1.0 / 140.0, 0.5)
    assert (f.start_tick, f.end_tick) == (6, 6 + 420)
    assert not f.active(5) and f.active(6) and f.active(425) and not f.active(426)
    forever = Fault.compass_dead(2.0, math.inf)
    assert forever.end_tick is None and forever.active(10**9)
    with pytest.raises(AttributeError):
        f.start_s = 0.0  # frozen


# ------------------------------------------------------------------ the injector


def test_compass_dead_delivers_no_compass_only_inside_the_window():
    inj = _injector(Fault.compass_dead(0.5, 1.0))
    assert inj.sample(419, SAMPLE) is SAMPLE
    assert inj.sample(420, SAMPLE) == SensorSample(SAMPLE.wheel_speeds_mps, 1.0, None)
    assert inj.sample(1259, SAMPLE).compass_rad is None
    assert inj.sample(1260, SAMPLE) is SAMPLE
    assert inj.compass_dropped == 2


def test_gyro_saturation_clips_at_the_fault_full_scale():
    inj = _injector(Fault.gyro_saturation(0.0, 1.0, 0.8))
    assert inj.sample(6, SAMPLE).gyro_rad_s == 0.8
    assert inj.sample(12, SensorSample(SAMPLE.wheel_speeds_mps, -3.0, None)).gyro_rad_s == -0.8
    assert inj.sample(18, SensorSample(SAMPLE.wheel_speeds_mps, 0.5, None)).gyro_rad_s == 0.5
    assert inj.gyro_clipped == 2


def test_stuck_encoder_reads_zero_and_glitches_are_seeded_spikes():
    inj = _injector(Fault.encoder_stuck(0.0, 1.0, wheel=2))
    assert inj.sample(6, SAMPLE).wheel_speeds_mps == (0.1, -0.2, 0.0, -0.4)

    def spikes(seed, key=(0, 0)):
        i = FaultInjector(4, Periodic(6), seed, key, 0.09)
        i.add(Fault.encoder_glitch(0.0, math.inf, wheel=1, spike_mps=0.5, probability=0.2))
        return np.array([i.sample(6 * k, SAMPLE).wheel_speeds_mps for k in range(2000)])

    a, b = spikes(3), spikes(3)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, spikes(4)) and not np.array_equal(a, spikes(3, (1, 0)))
    delta = a[:, 1] - SAMPLE.wheel_speeds_mps[1]
    assert set(np.round(np.unique(delta), 12)) == {-0.5, 0.0, 0.5}
    assert np.mean(delta != 0.0) == pytest.approx(0.2, abs=0.03)
    assert np.all(a[:, [0, 2, 3]] == SAMPLE.wheel_speeds_mps[0::2] + SAMPLE.wheel_speeds_mps[3:])


def test_a_push_is_one_impulse_or_spread_over_its_control_periods():
    inj = _injector(Fault.push(0.01, 0.5, math.pi / 2, offset_m=0.05))
    v = np.zeros(3)
    for k in range(0, 60, 6):
        inj.push_velocity(k, v, 2.5, 0.01)
    # all at the first control tick at or after 0.01 s (tick 8.4 → 12)
    assert v == pytest.approx([0.0, 0.5 / 2.5, 0.05 * 0.5 / 0.01])
    assert inj.pushes == 1
    spread = _injector(Fault.push(0.0, 0.6, 0.0, duration_s=0.1))  # 84 ticks: 14 periods
    v = np.zeros(3)
    for k in range(0, 840, 6):
        spread.push_velocity(k, v, 2.0, 0.01)
    assert v == pytest.approx([0.3, 0.0, 0.0]) and spread.pushes == 14


@pytest.mark.parametrize(("fault", "field"), [
    (Fault.encoder_stuck(0.0, 1.0, wheel=4), "wheel"),
    (Fault.push(0.0, 0.5, 0.0, offset_m=0.2), "offset_m"),
    (Fault.camera_frame_loss(0.0, 1.0, 0.2), "kind"),
    ("compass_dead", "fault"),
])
def test_a_fault_that_does_not_fit_the_robot_is_refused(fault, field):
    w = _world()
    with pytest.raises(ValueError, match=rf"^{field}:"):
        w.inject_fault("blue", 0, fault)
    assert w.robot_faults("blue", 0) is None


def test_a_fault_whose_window_is_over_is_refused():
    w = _world()
    w.run_for(1.0)
    with pytest.raises(ValueError, match=r"^start_s:"):
        w.inject_fault("blue", 0, Fault.radio_loss(0.2, 0.5))
    with pytest.raises(ValueError, match=r"^start_s:"):
        w.inject_fault("blue", 0, Fault.push(0.5, 0.5, 0.0))
    w.inject_fault("blue", 0, Fault.radio_loss(0.5, 1.0))  # still running: accepted
    with pytest.raises(ValueError, match=r"^robot_id:"):
        w.inject_fault("blue", 3, Fault.radio_loss(2.0, 1.0))


# ------------------------------------------------------------------ in the world


DRIVE = MotionCommand(0.0, 0.3, 0.0)


def _run(w, seconds=1.5, command=DRIVE):
    w.command("blue", 0, command)
    w.run_for(seconds)
    return w.robot_log("blue", 0)


def test_without_faults_nothing_changes_and_faults_are_seeded():
    plain = _run(_world(seed=5))
    late = _world(seed=5)
    late.inject_fault("blue", 0, Fault.encoder_glitch(1.0, 0.5, 0, 0.5, 0.3))
    faulty = _run(late)
    before = plain.t_s < 1.0
    for name in ("theta_unwrapped_rad", "estimate_rad", "gyro_rad_s", "wheel_speeds_mps",
                 "voltages_v", "x_m"):
        a, b = getattr(plain, name), getattr(faulty, name)
        assert np.array_equal(a[before], b[before]), name  # bit for bit until the fault
    assert not np.array_equal(plain.wheel_speeds_mps, faulty.wheel_speeds_mps)
    again = _world(seed=5)
    again.inject_fault("blue", 0, Fault.encoder_glitch(1.0, 0.5, 0, 0.5, 0.3))
    assert np.array_equal(_run(again).theta_unwrapped_rad, faulty.theta_unwrapped_rad)


def test_the_log_records_the_readings_as_the_controller_received_them():
    w = _world(seed=2)
    for f in (Fault.compass_dead(0.5, 0.5), Fault.encoder_stuck(0.5, 0.5, wheel=3),
              Fault.gyro_saturation(0.5, 0.5, 0.05)):
        w.inject_fault("blue", 0, f)
    log = _run(w, 1.5, MotionCommand(0.0, 0.3, 1.0))  # turning while driving
    inside = (log.t_s >= 0.5) & (log.t_s < 1.0)
    assert np.all(np.isnan(log.compass_rad[inside]))
    assert np.sum(~np.isnan(log.compass_rad[~inside])) >= 19
    assert np.all(log.wheel_speeds_mps[inside, 3] == 0.0)
    assert np.all(np.abs(log.gyro_rad_s[inside]) <= 0.05)
    assert np.max(np.abs(log.gyro_rad_s[~inside])) > 0.5
    faults = w.robot_faults("blue", 0)
    assert faults.compass_dropped == 10 and faults.encoder_frozen == 70
    assert len(faults.faults) == 3


def test_radio_loss_reaches_the_watchdog():
    w = _world(seed=3)
    w.inject_fault("blue", 0, Fault.radio_loss(1.0, 0.5))
    log = _run(w, 2.0)
    assert w.robot_faults("blue", 0).commands_lost == 70  # 0.5 s of 140 Hz periods
    # robot_ctrl.runtime.ControlLoop: the last command stays in force until none came
    # for more than 0.25 s, then the robot is told to stop and hold its present heading.
    stopped = log.command[:, 1] == 0.0
    t_stop = log.t_s[stopped]
    assert t_stop[0] == pytest.approx(1.0 - 1 / 140 + 0.25, abs=1.01 / 140)
    assert t_stop[-1] == pytest.approx(1.5 - 1 / 140, abs=1e-9)  # the radio is back at 1.5 s
    assert np.all(stopped[(log.t_s >= t_stop[0]) & (log.t_s < 1.5)])
    first = int(np.argmax(stopped))  # the heading it believed when the watchdog fired:
    assert np.all(log.command[stopped, 2] == log.estimate_rad[first - 1])
    assert np.all(log.command[log.t_s >= 1.5, 1] == 0.3)


def test_a_push_changes_the_true_velocity_by_impulse_over_mass():
    w = _world(seed=4, perfect=True)
    w.inject_fault("blue", 0, Fault.push(0.5, 0.5, math.pi / 2, offset_m=0.04))
    w.run_until(420)
    vx0, vy0, w0 = w.robot_velocity("blue", 0)
    w.step(1)  # tick 420 is a control tick: the push acts, then traction for one tick
    vx1, vy1, w1 = w.robot_velocity("blue", 0)
    spec = w.robot_spec("blue", 0).chassis
    # minus one tick of wheel friction: at most μ·m·g/m·dt = 0.009 m/s and
    # μ·m·g·R/I·dt = 0.23 rad/s (μ = 0.8, R = 0.08 m, I = 0.0081 kg·m², dt = 1/840 s)
    dv, dw = 0.5 / spec.mass_kg, 0.04 * 0.5 / spec.yaw_inertia_kgm2
    assert dv - 0.01 < vy1 - vy0 < dv + 0.002  # (+ the controller's own correction)
    assert dw - 0.25 < w1 - w0 < dw + 0.02
    assert abs(vx1 - vx0) < 0.01


def test_snapshot_and_restore_keep_the_faults():
    w = _world(seed=6)
    w.inject_fault("blue", 0, Fault.encoder_glitch(0.2, 2.0, 2, 0.4, 0.5))
    w.inject_fault("blue", 0, Fault.radio_loss(0.8, 0.4))
    w.command("blue", 0, MotionCommand(0.0, 0.3, 0.0))
    w.run_for(0.5)
    copy = World.restore(w.snapshot())
    w.run_for(1.0)
    copy.run_for(1.0)
    assert w.robot_truth("blue", 0) == copy.robot_truth("blue", 0)
    assert w.robot_faults("blue", 0).encoder_spikes == copy.robot_faults("blue", 0).encoder_spikes


# ------------------------------------------------------------------ camera frames


class _Clock:
    tick = 0


def test_camera_frame_loss_drops_the_fraction_inside_its_window_seeded():
    def frames(seed):
        clock = _Clock()
        got = []
        loss = CameraFrameLoss(clock, [Fault.camera_frame_loss(1.0, 10.0, 0.2)],
                               lambda i, t, f: got.append(i), seed=seed)
        for k in range(0, 14 * 900, 14):  # 15 s of 60 Hz frames
            clock.tick = k
            loss(k // 14, k / 840, None)
        return got, loss

    got, loss = frames(1)
    assert got[:60] == list(range(60))  # before 1 s: every frame
    assert all(i in got for i in range(660, 900))  # after 11 s: every frame
    assert loss.dropped + loss.delivered == 900
    assert loss.dropped / 600 == pytest.approx(0.2, abs=0.04)
    assert loss.loss_fraction == loss.dropped / 900
    assert frames(1)[0] == got and frames(2)[0] != got
    with pytest.raises(ValueError, match=r"^faults:"):
        CameraFrameLoss(_Clock(), [Fault.radio_loss(0.0, 1.0)], None)
    with pytest.raises(ValueError, match=r"^seed:"):
        CameraFrameLoss(_Clock(), [], None, seed=-1)
