"""World.restore accepts only what World.snapshot writes, and never runs code from the bytes."""

import hashlib
import io
import os
import pickle
import struct

import numpy as np
import pytest

from robot_ctrl import MotionCommand
from sim2d import Field, World
from sim2d import snapshot as fmt


def _wrap(payload: bytes, version: int = fmt.FORMAT_VERSION) -> bytes:
    """A well-formed container around any payload (what an attacker can write too)."""
    return (fmt.MAGIC + struct.pack(">HQ", version, len(payload))
            + hashlib.sha256(payload).digest() + payload)


def _world(seed=3):
    w = World(Field.lab(), seed=seed)
    w.add_robot("blue", 0, -0.5, 0.0, 0.0)
    w.add_robot("yellow", 1, 0.8, 0.4, 1.0, mode="kalman")
    w.add_ball(0.2, -0.3, 1.0, 0.5)
    w.command("blue", 0, MotionCommand(0.1, 0.4, 0.5))
    w.run_for(0.5)
    return w


class _System:
    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


class _Eval:
    def __reduce__(self):
        return (eval, ("__import__('os').system('true')",))


def test_a_pickle_whose_reduce_calls_os_system_is_refused_and_not_run(tmp_path):
    marker = tmp_path / "pwned"
    evil = pickle.dumps(_System(marker), protocol=5)
    for data in (evil, _wrap(evil), _wrap(pickle.dumps(_System(marker), protocol=0))):
        with pytest.raises(ValueError, match=r"^snapshot: ") as exc:
            World.restore(data)
        assert "system" in str(exc.value) or "bare pickle" in str(exc.value)
    assert not marker.exists()


@pytest.mark.parametrize("payload", [
    pickle.dumps(_Eval(), protocol=5),
    pickle.dumps(_Eval(), protocol=2),
    # getattr gadgets: reach os through a listed class's module globals
    b"\x80\x05cbuiltins\ngetattr\n(csim2d.world\nWorld\nV__init__\ntR.",
    b"\x80\x05cbuiltins\n__import__\n(Vos\ntR.",
    b"\x80\x05csubprocess\nPopen\n(Vtrue\ntR.",
    # numpy's generator helper would call any callable handed to it
    b"\x80\x05cnumpy.random._pickle\n__generator_ctor\n(G@\x00\x00\x00\x00\x00\x00\x00"
    b"ctime\nsleep\ntR.",
    # a listed function may be stored, not called
    b"\x80\x05ctime\nsleep\n(G@\x00\x00\x00\x00\x00\x00\x00tR.",
    # BUILD may not set attributes of a class
    b"\x80\x05csim2d.world\nWorld\n(N}Vrun_for\nctime\nsleep\nstbN.",
])
def test_crafted_payloads_are_refused_by_name(payload):
    with pytest.raises(ValueError, match=r"^snapshot: refuses"):
        World.restore(_wrap(payload))
    assert World.run_for is not __import__("time").sleep


@pytest.mark.parametrize(("mangle", "message"), [
    (lambda s: s[:-100], "truncated"),
    (lambda s: s[:40], "truncated"),
    (lambda s: s + b"\x00", "extra bytes"),
    (lambda s: s[:200] + bytes([s[200] ^ 0x01]) + s[201:], "corrupted"),
    (lambda s: s[:16] + struct.pack(">H", 0) + s[18:], "format version 0 is not supported"),
    (lambda s: s[:16] + struct.pack(">H", 2) + s[18:], "format version 2 is not supported"),
    (lambda s: b"GIF89a" + s[6:], "not a World snapshot"),
    (lambda s: s[58:], "bare pickle"),  # the payload alone: the format before version 1
    (lambda s: "text", "must be the bytes"),
    (lambda s: None, "must be the bytes"),
])
def test_damaged_foreign_or_old_snapshots_are_refused_with_the_reason(mangle, message):
    snap = _world().snapshot()
    with pytest.raises(ValueError, match=f"^snapshot: .*{message}"):
        World.restore(mangle(snap))


def test_a_well_formed_container_must_hold_a_world():
    with pytest.raises(ValueError, match=r"^snapshot: holds a list, not a World"):
        World.restore(_wrap(pickle.dumps([1, 2, 3])))
    with pytest.raises(ValueError, match=r"^snapshot: the payload does not unpickle"):
        World.restore(_wrap(b"\x80\x05garbage"))


def test_header_layout_is_as_documented():
    snap = _world().snapshot()
    assert snap[:16] == b"smallsize-world\x00"
    version, length = struct.unpack(">HQ", snap[16:26])
    assert (version, length) == (1, len(snap) - 58)
    assert snap[26:58] == hashlib.sha256(snap[58:]).digest()
    assert snap[58:60] == b"\x80\x05"  # pickle protocol 5


def test_a_good_snapshot_round_trips_bit_identically():
    w = _world(seed=9)
    snap = w.snapshot()
    a = World.restore(snap)
    b = World.restore(World.restore(snap).snapshot())  # a snapshot of a restored world too
    for world in (w, a, b):
        world.command("yellow", 1, MotionCommand(0.3, 0.0, -1.0))
        world.run_for(1.0)
    for other in (a, b):
        assert other.tick == w.tick and other.events == w.events
        for key in w.robots():
            assert other.robot_truth(*key) == w.robot_truth(*key)
            assert other.robot_velocity(*key) == w.robot_velocity(*key)
            assert other.robot_estimate(*key) == w.robot_estimate(*key)
            la, lb = w.robot_log(*key), other.robot_log(*key)
            assert np.array_equal(la.x_m, lb.x_m) and np.array_equal(la.gyro_rad_s, lb.gyro_rad_s)
        assert other.ball_truth() == w.ball_truth()


def _count_frames(world):  # a module-level callback
    world.frames = getattr(world, "frames", 0) + 1


def test_a_callback_is_restored_once_the_application_allows_it():
    w = _world()
    w.add_periodic(14, _count_frames)
    snap = w.snapshot()
    with pytest.raises(ValueError, match=r"^snapshot: refuses .*_count_frames"):
        World.restore(snap)
    fmt.allow(_count_frames)
    copy = World.restore(snap)
    copy.run_for(14 / 840)
    assert copy.frames == 1
    with pytest.raises(ValueError, match=r"^allow: "):
        fmt.allow(lambda world: None)


def test_every_class_a_snapshot_holds_is_listed():
    """A new class in a World's state must be added to SNAPSHOT_CLASSES (with thought)."""
    seen = set()

    class Recorder(pickle.Unpickler):
        def find_class(self, module, name):
            seen.add((module, name))
            return super().find_class(module, name)

    Recorder(io.BytesIO(pickle.dumps(_world(), protocol=5))).load()
    listed = (fmt.SNAPSHOT_CLASSES | fmt.SNAPSHOT_RECONSTRUCTORS | fmt.SNAPSHOT_VALUES
              | {("builtins", "getattr")})
    assert seen <= listed, seen - listed
