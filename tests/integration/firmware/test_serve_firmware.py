"""``sim serve --controller firmware``: the served robots run the C99 controller (double
build) and do exactly what the Python-controlled robots do, rate commands included."""

from __future__ import annotations

import numpy as np
import pytest

from sim2d.firmware import find_compiler
from sim2d.server import ServerConfig, SimServer
from sim2d.server_protocol import VisionNoise
from sslproto.messages import RobotControl

pytestmark = pytest.mark.skipif(find_compiler() is None, reason="no C compiler")


class _Drop:
    def send(self, payload: bytes) -> int:
        return len(payload)


def _served(controller: str) -> np.ndarray:
    config = ServerConfig(speed=None, control_port=0, blue_port=0, yellow_port=0,
                          noise=VisionNoise.none(), seed=3, controller=controller)
    with SimServer(config, vision_sender=_Drop()) as server:
        msg = RobotControl()
        local = msg.robot_commands.add(id=1).move_command.local_velocity
        local.forward, local.left, local.angular = 0.5, 0.2, 1.5      # a rate command
        wheel = msg.robot_commands.add(id=2).move_command.wheel_velocity
        wheel.front_right = wheel.back_right = wheel.back_left = wheel.front_left = 0.1
        payload = msg.SerializeToString()
        poses = []
        for _ in range(60):                   # 1 s: a command every camera frame
            server.handle("blue", payload)
            server.world.step(14)
            poses.append([p[2:] for p in server.world.robot_poses()])
        return np.array(poses)


def test_served_firmware_robots_are_the_python_robots():
    python, firmware = _served("python"), _served("firmware")
    assert np.array_equal(python, firmware)
    turned = python[-1, 1, 2] - python[0, 1, 2]          # blue 1 turned under the rate
    assert abs(turned) > 0.5


def test_a_bad_controller_is_refused():
    with pytest.raises(ValueError, match="controller"):
        ServerConfig(controller="rust")
