"""Factories of wire packets for the viewer's tests (league messages built by hand)."""

from __future__ import annotations

from sslproto.messages import HeadingEstimates, Referee, SSL_WrapperPacket, Team
from vision.field import Field
from vision.wire import field_size


def geometry_bytes(field: Field | None = None) -> bytes:
    packet = SSL_WrapperPacket()
    packet.geometry.field.CopyFrom(field_size(field or Field.division_b()))
    return packet.SerializeToString()


def detection_bytes(robots, ball=None, *, frame=0, t_s=0.0, camera=0) -> bytes:
    """``robots``: (team, id, x_mm, y_mm, orientation_rad, confidence)."""
    packet = SSL_WrapperPacket()
    d = packet.detection
    d.frame_number, d.t_capture, d.t_sent, d.camera_id = frame, t_s, t_s, camera
    for team, rid, x, y, th, conf in robots:
        group = d.robots_blue if team == "blue" else d.robots_yellow
        group.add(confidence=conf, robot_id=rid, x=x, y=y, orientation=th, pixel_x=0,
                  pixel_y=0)
    if ball is not None:
        d.balls.add(confidence=1.0, x=ball[0], y=ball[1], pixel_x=0, pixel_y=0)
    return packet.SerializeToString()


def referee_bytes(command="STOP", stage="NORMAL_FIRST_HALF", *, counter=0, blue=0, yellow=0,
                  time_left_us=300_000_000, next_command=None, events=()) -> bytes:
    msg = Referee(packet_timestamp=1, stage=Referee.Stage.Value(stage),
                  stage_time_left=time_left_us, command=Referee.Command.Value(command),
                  command_counter=counter, command_timestamp=1)
    for info, name, score in ((msg.blue, "Blue", blue), (msg.yellow, "Yellow", yellow)):
        info.name, info.score = name, score
        info.red_cards = info.yellow_cards = info.timeouts = info.timeout_time = 0
        info.goalkeeper = 0
    if next_command is not None:
        msg.next_command = Referee.Command.Value(next_command)
    for kind in events:
        msg.game_events.add(type=kind)
    return msg.SerializeToString()


def estimates_bytes(rows, *, frame=0, t_s=0.0) -> bytes:
    """``rows``: (team, id, true_rad, believed_rad)."""
    msg = HeadingEstimates(frame_number=frame, t_capture=t_s)
    for team, rid, true, believed in rows:
        r = msg.robots.add(true_heading=true, believed_heading=believed, estimator="fusion")
        r.robot_id.id, r.robot_id.team = rid, Team.Value(team.upper())
    return msg.SerializeToString()
