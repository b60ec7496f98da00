"""The 840 Hz tick engine's fast paths give the numbers of the plain ones, bit for bit.

* :class:`sim2d.space_io.SpaceIO` against pymunk's ``get_space_bodies`` /
  ``set_space_bodies`` / ``Space.step``;
* contact events read after the step (first contacts only reach Python) against a
  post-solve callback recording every first contact, as the world once did;
* the traction kernel (robots solved side by side, per-wheel constants computed once)
  against the per-robot solver written out in plain Python;
* the table of due parts against the scheduler asked tick by tick.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk
import pymunk.batch as pmb

from robot_ctrl import MotionCommand
from sim2d import Field, World, kernels
from sim2d.clock import DT_S, tick_time_s
from sim2d.space_io import SpaceIO

_GET = pmb.BodyFields.POSITION | pmb.BodyFields.ANGLE | pmb.BodyFields.VELOCITY \
    | pmb.BodyFields.ANGULAR_VELOCITY
_SET = pmb.BodyFields.VELOCITY | pmb.BodyFields.ANGULAR_VELOCITY


def _bouncing_space(seed: int) -> pymunk.Space:
    """Eight discs in a box, random velocities: contacts every few steps."""
    rng = np.random.default_rng(seed)
    space = pymunk.Space()
    for a, b in (((-1, -1), (1, -1)), ((1, -1), (1, 1)), ((1, 1), (-1, 1)), ((-1, 1), (-1, -1))):
        seg = pymunk.Segment(space.static_body, a, b, 0.01)
        seg.elasticity = 0.9
        space.add(seg)
    for k in range(8):
        body = pymunk.Body(1.0, pymunk.moment_for_circle(1.0, 0.0, 0.1))
        body.position = (-0.7 + 0.2 * k, 0.3 * math.sin(k))
        body.velocity = tuple(rng.uniform(-2.0, 2.0, 2))
        shape = pymunk.Circle(body, 0.09)
        shape.elasticity = 0.8
        shape.friction = 0.5
        space.add(body, shape)
    return space


def _state(space: pymunk.Space) -> list[tuple[float, ...]]:
    return [(*b.position, b.angle, *b.velocity, b.angular_velocity) for b in space.bodies]


def test_space_io_reads_writes_and_steps_as_pymunk_does():
    plain, fast = _bouncing_space(3), _bouncing_space(3)
    buf_get, buf_set = pmb.Buffer(), pmb.Buffer()
    pmb.get_space_bodies(plain, pmb.BodyFields.BODY_ID, buf_get)
    count = len(buf_get.int_buf()) // 8  # the records pymunk iterates (the static body too)
    io = SpaceIO(fast, _GET, _SET, count)
    stride = pmb.get_body_layout(_GET).float_stride
    vel = pmb.get_body_layout(_GET)[pmb.BodyFields.VELOCITY][0]
    for _ in range(600):
        buf_get.clear()
        pmb.get_space_bodies(plain, _GET, buf_get)
        expected = np.frombuffer(buf_get.float_buf(), dtype=np.float64).reshape(-1, stride)
        got = io.read()
        assert got.tobytes() == expected.tobytes()
        # damp every body a little through the batch writers, then step
        out = expected[:, vel:vel + 3] * 0.999
        buf_set.set_float_buf(np.ascontiguousarray(out))
        pmb.set_space_bodies(plain, _SET, buf_set)
        io.out[:] = got[:, vel:vel + 3] * 0.999
        io.write()
        plain.step(DT_S)
        io.step(DT_S)
    assert _state(fast) == _state(plain)


def _pushing_world(controller: str = "python") -> World:
    """Twelve robots driving into the +y wall and into each other (≈ 17 contacts a tick)."""
    world = World(Field.division_b(), seed=5)
    for row, team in enumerate(("blue", "yellow")):
        for i in range(6):
            world.add_robot(team, i, -1.15 + 0.2 * i + 0.1 * row, 3.195 - 0.2 * row,
                            math.pi / 2, controller=controller)
            world.command(team, i, MotionCommand(0.2 if i % 2 else -0.2, 1.0, math.pi / 2))
    world.add_ball(0.0, 2.0, 0.0, 2.0)
    return world


def test_contact_events_are_those_a_post_solve_callback_records():
    world = _pushing_world()
    recorded: list[tuple] = []
    names = world._names

    def post_solve(arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        # what the world's post-solve callback did before contacts were read after the step
        if not arbiter.is_first_contact:
            return
        impulse = arbiter.total_impulse.length
        if impulse < 1e-4:
            return
        a, b = arbiter.shapes
        k = world.tick
        recorded.append((k, tick_time_s(k), "collision", names.get(a.body.id, "wall"),
                         names.get(b.body.id, "wall"), float(impulse)))

    world.space.on_collision(post_solve=post_solve)  # beside the world's own begin
    world.run_for(1.0)
    events = [(e.tick, e.t_s, e.kind, e.body_a, e.body_b, e.impulse_ns) for e in world.events
              if e.kind == "collision"]
    assert len(events) > 100  # walls, robots and the ball, first contacts again and again
    pairs = {frozenset(e[3:5]) for e in events}
    assert any("wall" in p for p in pairs) and any("ball" in p for p in pairs)
    assert any(not p & {"wall", "ball"} for p in pairs)  # robot against robot
    assert events == recorded


def _traction_reference(body, angle, wheel, geom, drive, voltage, slip, dt) -> None:
    """The traction step of :func:`sim2d.kernels.wheel_traction_step`, one robot after
    the other, every per-wheel term evaluated inline (as the kernel once did)."""
    n, nw = body.shape[0], wheel.shape[1]
    for i in range(n):
        m, iz, kt, rw, imax, g, vs, visc, coul, mud, mul = (float(v) for v in drive[i])
        c, s = math.cos(angle[i]), math.sin(angle[i])
        vf = c * body[i, 0] + s * body[i, 1]
        vl = -s * body[i, 0] + c * body[i, 1]
        om = float(body[i, 2])
        pd, pl = [0.0] * nw, [0.0] * nw
        for j in range(nw):
            jw = geom[i, j, 5]
            v_cmd = min(max(voltage[i, j], -vs), vs)
            ww = wheel[i, j, 0]
            cur = min(max((v_cmd - kt * g * ww) / rw, -imax), imax)
            wheel[i, j, 2] = cur
            w_new = ww + dt * (g * kt * cur - visc * ww) / jw
            dw_c = dt * coul / jw
            wheel[i, j, 0] = (w_new - dw_c if w_new > dw_c else
                              w_new + dw_c if w_new < -dw_c else 0.0)
        for _ in range(kernels.TRACTION_ITERATIONS):
            for j in range(nw):
                df, dl, px, py, r, jw, nrm = (float(v) for v in geom[i, j])
                cf, cl = vf - om * py, vl + om * px
                lever = px * dl - py * df
                k_d = 1.0 / m + lever * lever / iz + r * r / jw
                s_d = r * wheel[i, j, 0] - (df * cf + dl * cl)
                lim = mud * nrm * dt
                p_new = min(max(pd[j] + s_d / k_d, -lim), lim)
                dp = p_new - pd[j]
                pd[j] = p_new
                vf += dp * df / m
                vl += dp * dl / m
                om += dp * lever / iz
                wheel[i, j, 0] -= r * dp / jw
                ef, el = -dl, df
                cf, cl = vf - om * py, vl + om * px
                lever_e = px * el - py * ef
                k_e = 1.0 / m + lever_e * lever_e / iz
                lim_e = mul * nrm * dt
                q_new = min(max(pl[j] - (ef * cf + el * cl) / k_e, -lim_e), lim_e)
                dq = q_new - pl[j]
                pl[j] = q_new
                vf += dq * ef / m
                vl += dq * el / m
                om += dq * lever_e / iz
        for j in range(nw):
            df, dl, px, py = (float(v) for v in geom[i, j, :4])
            cf, cl = vf - om * py, vl + om * px
            slip[i, j] = geom[i, j, 4] * wheel[i, j, 0] - (df * cf + dl * cl)
            wheel[i, j, 1] += dt * wheel[i, j, 0]
        body[i, 0] = c * vf - s * vl
        body[i, 1] = s * vf + c * vl
        body[i, 2] = om


def test_traction_kernel_is_the_per_robot_solver_bit_for_bit():
    world = _pushing_world()
    world.run_for(0.3)  # built robots, voltages of a real push (slip at some wheels)
    rng = np.random.default_rng(11)
    n, nw = world._wheel.shape[:2]
    for step in range(40):
        body = world._bodyv + rng.normal(0.0, 0.5, (n, 3))
        angle = rng.uniform(-math.pi, math.pi, n)
        wheel = world._wheel + rng.normal(0.0, 5.0, (n, nw, 3))
        voltage = rng.uniform(-20.0, 20.0, (n, nw))  # beyond the supply: clipped
        if step % 4 == 0:
            wheel[:, :, 0] = 0.0  # Coulomb friction holds a stopped wheel
        b1, w1, s1 = body.copy(), wheel.copy(), np.zeros((n, nw))
        b2, w2, s2 = body.copy(), wheel.copy(), np.zeros((n, nw))
        kernels.wheel_traction_step(b1, angle, w1, world._drive, world._traction, voltage, s1,
                                    DT_S)
        _traction_reference(b2, angle, w2, world._geom, world._drive, voltage, s2, DT_S)
        assert b1.tobytes() == b2.tobytes()
        assert w1.tobytes() == w2.tobytes()
        assert s1.tobytes() == s2.tobytes()
        assert np.abs(s1).max() > 1e-3  # some wheels slip: the clamps were exercised


def test_due_parts_come_from_the_table_as_from_the_scheduler():
    for periods in ((14, 7, 1), (5039,)):  # a short cycle (tabulated) and a long one (not)
        world = World(Field.lab(), seed=1)
        world.add_robot("blue", 0, 0.0, 0.0, 0.0)
        seen: list[tuple[str, int]] = []
        for k, period in enumerate(periods):
            name = f"p{k}"
            world.add_periodic(period, lambda w, name=name, seen=seen: seen.append(
                (name, w.tick)), offset_ticks=period // 2, name=name)
        world.step(3000)
        expected = [(part.name, t) for t in range(3000)
                    for part in world._scheduler.due(t) if part.name.startswith("p")]
        assert seen == expected
        assert bool(world._due_table) == (periods != (5039,))


def test_a_snapshot_naming_the_post_solve_callback_restores_to_the_begin_callback():
    from sim2d.snapshot import dump_world, load_world

    reference, old_style = _pushing_world(), _pushing_world()
    # the handler snapshots of the post-solve days carry
    old_style.space.on_collision(begin=pymunk.empty_callback,
                                 post_solve=old_style._on_post_solve)
    for w in (reference, old_style):
        w.run_for(0.3)
    restored = load_world(dump_world(old_style), World)
    handler = restored.space._handlers[(None, None)]
    assert handler.post_solve is None and handler.begin == restored._on_contact_begin
    continued = load_world(dump_world(reference), World)
    for w in (restored, continued):
        w.run_for(0.3)
    assert restored.events == continued.events
    assert len(restored.events) > len(reference.events)
