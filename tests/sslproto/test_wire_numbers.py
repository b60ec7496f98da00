"""Our messages put each field on the wire under the league's number and wire type.

Every message is filled in full, serialized by protobuf, and read back by protoc's
schema-less ``--decode_raw`` (:mod:`.rawdecode`); the field numbers and wire kinds it
finds are compared with the tables below, written from the protocols' documented field
tables (SSL-Vision, the tracker, the game controller, the simulation protocol) — not
from our .proto files.

``--decode_raw`` shows length-delimited bytes as a message whenever they happen to parse
as one, so the strings here start with a byte that cannot begin a field ('G', 'g', ...)
or cannot complete one.
"""

from __future__ import annotations

import pytest

from sslproto.messages import (
    GameEvent,
    Referee,
    RobotControl,
    RobotControlResponse,
    SimulatorCommand,
    SimulatorResponse,
    SSL_WrapperPacket,
    Team,
    TrackerWrapperPacket,
)
from tests.sslproto.rawdecode import (
    BYTES,
    FIXED32,
    FIXED64,
    MESSAGE,
    VARINT,
    child,
    decode_raw,
    kinds,
)

pytest.importorskip("grpc_tools", reason="grpcio-tools (the test extra) runs protoc")

F32, F64, VAR, LEN, MSG = FIXED32, FIXED64, VARINT, BYTES, MESSAGE

# ---------------------------------------------------------------- documented tables

WRAPPER = {1: MSG, 2: MSG, 3: VAR}                      # detection, geometry, source
DETECTION_FRAME = {1: VAR, 2: F64, 3: F64, 4: VAR, 5: MSG, 6: MSG, 7: MSG, 8: F64}
DETECTION_BALL = {1: F32, 2: VAR, 3: F32, 4: F32, 5: F32, 6: F32, 7: F32}
DETECTION_ROBOT = {1: F32, 2: VAR, 3: F32, 4: F32, 5: F32, 6: F32, 7: F32, 8: F32}
GEOMETRY_DATA = {1: MSG, 2: MSG, 3: MSG}                # field, calib, models
FIELD_SIZE = {1: VAR, 2: VAR, 3: VAR, 4: VAR, 5: VAR, 6: MSG, 7: MSG, 8: VAR, 9: VAR,
              10: VAR, 11: VAR, 12: VAR, 13: VAR, 14: F32, 15: F32, 16: VAR, 17: VAR}
LINE_SEGMENT = {1: LEN, 2: MSG, 3: MSG, 4: F32, 5: VAR}
CIRCULAR_ARC = {1: LEN, 2: MSG, 3: F32, 4: F32, 5: F32, 6: F32, 7: VAR}
CAMERA_CALIBRATION = {1: VAR, **{n: F32 for n in range(2, 16)}, 16: VAR, 17: VAR}
BALL_MODELS = {1: MSG, 2: MSG}
STRAIGHT_TWO_PHASE = {1: F64, 2: F64, 3: F64}

TRACKER_WRAPPER = {1: LEN, 2: LEN, 3: MSG}              # uuid, source_name, tracked_frame
TRACKED_FRAME = {1: VAR, 2: F64, 3: MSG, 4: MSG, 5: MSG, 6: VAR}
TRACKED_BALL = {1: MSG, 2: MSG, 3: F32}
TRACKED_ROBOT = {1: MSG, 2: MSG, 3: F32, 4: MSG, 5: F32, 6: F32}
KICKED_BALL = {1: MSG, 2: MSG, 3: F64, 4: F64, 5: MSG, 6: MSG}
ROBOT_ID = {1: VAR, 2: VAR}
VECTOR3 = {1: F32, 2: F32, 3: F32}

REFEREE = {1: VAR, 2: VAR, 3: VAR, 4: VAR, 5: VAR, 6: VAR, 7: MSG, 8: MSG, 9: MSG,
           10: VAR, 12: VAR, 15: VAR, 16: MSG, 17: MSG, 18: LEN, 19: VAR, 20: LEN}
TEAM_INFO = {1: LEN, 2: VAR, 3: VAR, 4: LEN, 5: VAR, 6: VAR, 7: VAR, 8: VAR, 9: VAR,
             10: VAR, 12: VAR, 13: VAR, 14: VAR, 15: VAR, 16: VAR, 17: VAR, 18: VAR, 19: VAR}
POINT = {1: F32, 2: F32}
GAME_EVENT_HEADER = {40: VAR, 41: LEN, 49: VAR, 50: LEN}  # type, origin, created, id

GAME_EVENT_ONEOF = {
    # payload field: (documented oneof number, documented Type value)
    "ball_left_field_touch_line": (6, 6),
    "ball_left_field_goal_line": (7, 7),
    "aimless_kick": (11, 11),
    "goal": (8, 8),
    "possible_goal": (39, 39),
    "attacker_too_close_to_defense_area": (19, 19),
    "defender_in_defense_area": (31, 31),
    "bot_crash_unique": (22, 22),
    "bot_crash_drawn": (21, 21),
    "bot_too_fast_in_stop": (28, 28),
    "keeper_held_ball": (13, 13),
    "no_progress_in_game": (2, 2),
    "placement_succeeded": (5, 5),
    "placement_failed": (3, 3),
    "bot_kicked_ball_too_fast": (18, 18),
    "attacker_double_touched_ball": (14, 14),
    "defender_too_close_to_kick_point": (29, 29),
    "bot_interfered_placement": (20, 20),
    "boundary_crossing": (43, 41),
    "invalid_goal": (44, 42),
}

SIMULATOR_COMMAND = {1: MSG, 2: MSG}                    # control, config
SIMULATOR_CONTROL = {1: MSG, 2: MSG, 3: F32}            # teleport_ball, teleport_robot, speed
TELEPORT_BALL = {1: F32, 2: F32, 3: F32, 4: F32, 5: F32, 6: F32, 7: VAR, 8: VAR, 9: VAR}
TELEPORT_ROBOT = {1: MSG, 2: F32, 3: F32, 4: F32, 5: F32, 6: F32, 7: F32, 8: VAR, 9: VAR}
SIMULATOR_CONFIG = {1: MSG, 2: MSG, 3: MSG, 4: VAR}
ROBOT_SPECS = {1: MSG, 2: F32, 3: F32, 4: F32, 7: F32, 8: F32, 9: F32, 10: MSG, 13: MSG,
               14: MSG}
ROBOT_CONTROL = {1: MSG}
ROBOT_COMMAND = {1: VAR, 2: MSG, 3: F32, 4: F32, 5: F32}
MOVE_LOCAL = {1: F32, 2: F32, 3: F32}                    # forward, left, angular
MOVE_WHEELS = {1: F32, 2: F32, 3: F32, 4: F32}
SIMULATOR_RESPONSE = {1: MSG}
SIMULATOR_ERROR = {1: LEN, 2: LEN}
ROBOT_CONTROL_RESPONSE = {1: MSG, 2: MSG}
ROBOT_FEEDBACK = {1: VAR, 2: VAR, 3: MSG}


# ------------------------------------------------------------------------ builders


def vision_packet() -> SSL_WrapperPacket:
    p = SSL_WrapperPacket(source=2)
    d = p.detection
    d.frame_number, d.t_capture, d.t_sent, d.camera_id = 7, 1.5, 1.75, 3
    d.t_capture_camera = 1.25
    d.balls.add(confidence=0.9, area=40, x=100.0, y=-200.0, z=1.0, pixel_x=320.0, pixel_y=240.0)
    robot = dict(confidence=1.0, robot_id=4, x=1.0, y=2.0, orientation=0.5, pixel_x=3.0,
                 pixel_y=4.0, height=150.0)
    d.robots_yellow.add(**robot)
    d.robots_blue.add(**robot)
    f = p.geometry.field
    (f.field_length, f.field_width, f.goal_width, f.goal_depth, f.boundary_width) = (
        9000, 6000, 1000, 180, 300)
    (f.penalty_area_depth, f.penalty_area_width, f.center_circle_radius, f.line_thickness,
     f.goal_center_to_penalty_mark, f.goal_height) = (1000, 2000, 500, 10, 6000, 155)
    f.ball_radius, f.max_robot_radius = 21.5, 90.0
    f.boundary_width_goal_line, f.goal_substitution_area_width = 300, 2000
    line = f.field_lines.add(name="TopTouchLine", thickness=10.0, type=2)
    line.p1.x, line.p1.y, line.p2.x, line.p2.y = -4500.0, 3000.0, 4500.0, 3000.0
    arc = f.field_arcs.add(name="CenterCircle", radius=500.0, a1=0.0, a2=6.28, thickness=10.0,
                           type=1)
    arc.center.x, arc.center.y = 0.0, 0.0
    cal = p.geometry.calib.add(camera_id=0, pixel_image_width=780, pixel_image_height=580)
    for i, name in enumerate(("focal_length", "principal_point_x", "principal_point_y",
                              "distortion", "q0", "q1", "q2", "q3", "tx", "ty", "tz",
                              "derived_camera_world_tx", "derived_camera_world_ty",
                              "derived_camera_world_tz")):
        setattr(cal, name, 1.0 + i)
    two = p.geometry.models.straight_two_phase
    two.acc_slide, two.acc_roll, two.k_switch = -3000.0, -260.0, 0.69
    chip = p.geometry.models.chip_fixed_loss
    chip.damping_xy_first_hop, chip.damping_xy_other_hops, chip.damping_z = 0.75, 0.95, 0.5
    return p


def tracker_packet() -> TrackerWrapperPacket:
    p = TrackerWrapperPacket(uuid="7f1c", source_name="TIGERs")
    t = p.tracked_frame
    t.frame_number, t.timestamp = 12, 1.7e9
    ball = t.balls.add(visibility=1.0)
    ball.pos.x, ball.pos.y, ball.pos.z = 1.0, 2.0, 0.0
    ball.vel.x, ball.vel.y, ball.vel.z = 0.5, 0.0, 0.0
    r = t.robots.add(orientation=0.3, vel_angular=0.1, visibility=0.9)
    r.robot_id.id, r.robot_id.team = 3, Team.BLUE
    r.pos.x, r.pos.y, r.vel.x, r.vel.y = 1.0, 1.0, 0.2, 0.0
    k = t.kicked_ball
    k.pos.x, k.pos.y = 0.0, 0.0
    k.vel.x, k.vel.y, k.vel.z = 4.0, 0.0, 0.0
    k.start_timestamp, k.stop_timestamp = 1.7e9, 1.7e9 + 2.0
    k.stop_pos.x, k.stop_pos.y = 3.0, 0.0
    k.robot_id.id, k.robot_id.team = 3, Team.BLUE
    t.capabilities.append(1)
    return p


def team_info(message: Referee.TeamInfo, name: str) -> None:
    message.name, message.score, message.red_cards, message.yellow_cards = name, 1, 0, 1
    message.yellow_card_times.extend([120_000_000])
    message.timeouts, message.timeout_time, message.goalkeeper = 4, 300_000_000, 0
    message.foul_counter, message.ball_placement_failures = 2, 0
    message.can_place_ball, message.max_allowed_bots = True, 6
    message.bot_substitution_intent, message.ball_placement_failures_reached = False, False
    message.bot_substitution_allowed, message.bot_substitutions_left = True, 5
    message.bot_substitution_time_left, message.hull_color = 10_000_000, 1


def referee_packet() -> Referee:
    r = Referee(packet_timestamp=1_700_000_000_000_000, stage=1, stage_time_left=-5,
                command=16, command_counter=3, command_timestamp=1_699_999_999_000_000,
                blue_team_on_positive_half=True, next_command=9,
                current_action_time_remaining=30_000_000, source_identifier="gc-1",
                match_type=1, status_message="ok")
    team_info(r.yellow, "yellow team")
    team_info(r.blue, "blue team")
    r.designated_position.x, r.designated_position.y = 1000.0, -500.0
    event = r.game_events.add(type=6, origin=["TIGERs"], created_timestamp=1, id="e1")
    event.ball_left_field_touch_line.by_team = Team.YELLOW
    event.ball_left_field_touch_line.by_bot = 2
    event.ball_left_field_touch_line.location.x = 1.0
    event.ball_left_field_touch_line.location.y = 3.0
    group = r.game_event_proposals.add(id="g1", accepted=False)
    group.game_events.add().CopyFrom(event)
    return r


def _fill_game_event(name: str) -> GameEvent:
    event = GameEvent(type=GAME_EVENT_ONEOF[name][1], origin=["autoref"],
                      created_timestamp=1_700_000_000_000_000, id="g1")
    payload = getattr(event, name)
    for field in payload.DESCRIPTOR.fields:
        if field.type == field.TYPE_MESSAGE:
            sub = getattr(payload, field.name)
            sub.x, sub.y = 1.0, 2.0
        elif field.type == field.TYPE_ENUM:
            setattr(payload, field.name, Team.BLUE)
        elif field.type == field.TYPE_FLOAT:
            setattr(payload, field.name, 0.5)
        elif field.type == field.TYPE_BOOL:
            setattr(payload, field.name, True)
        elif field.type == field.TYPE_STRING:
            setattr(payload, field.name, "why")
        else:
            setattr(payload, field.name, 3)
    return event


def simulator_command() -> SimulatorCommand:
    c = SimulatorCommand()
    b = c.control.teleport_ball
    b.x, b.y, b.z, b.vx, b.vy, b.vz = 0.1, 0.2, 0.0, 1.0, 0.0, 0.0
    b.teleport_safely, b.roll, b.by_force = True, True, False
    t = c.control.teleport_robot.add(x=1.0, y=2.0, orientation=0.5, v_x=0.1, v_y=0.2,
                                     v_angular=0.3, present=True, by_force=False)
    t.id.id, t.id.team = 1, Team.YELLOW
    c.control.simulation_speed = 1.0
    c.config.vision_port = 10020
    f = c.config.geometry.field
    f.field_length, f.field_width, f.goal_width, f.goal_depth, f.boundary_width = (
        9000, 6000, 1000, 180, 300)
    spec = c.config.robot_specs.add(radius=0.09, height=0.15, mass=2.5,
                                    max_linear_kick_speed=6.5, max_chip_kick_speed=5.0,
                                    center_to_dribbler=0.08)
    spec.id.id, spec.id.team = 1, Team.BLUE
    spec.limits.vel_absolute_max = 3.0
    w = spec.wheel_angles
    w.front_right, w.back_right, w.back_left, w.front_left = 0.5, 2.4, 3.9, 5.8
    spec.custom.add(type_url="type.googleapis.com/x.Y", value=b"\x08\x01")
    c.config.realism_config.custom.add(type_url="type.googleapis.com/x.Z", value=b"\x08\x02")
    return c


# ------------------------------------------------------------------------- tests


def test_vision_packet_numbers_and_wire_types():
    raw = decode_raw(vision_packet().SerializeToString())
    assert kinds(raw) == WRAPPER
    frame = child(raw, 1)
    assert kinds(frame) == DETECTION_FRAME
    assert [f.text for f in frame if f.number in (1, 4)] == ["7", "3"]
    assert kinds(child(frame, 5)) == DETECTION_BALL
    assert kinds(child(frame, 6)) == DETECTION_ROBOT
    assert kinds(child(frame, 7)) == DETECTION_ROBOT
    geometry = child(raw, 2)
    assert kinds(geometry) == GEOMETRY_DATA
    field = child(geometry, 1)
    assert kinds(field) == FIELD_SIZE
    assert [f.text for f in field if f.number in (1, 2)] == ["9000", "6000"]
    assert kinds(child(field, 6)) == LINE_SEGMENT
    assert kinds(child(field, 7)) == CIRCULAR_ARC
    assert kinds(child(geometry, 2)) == CAMERA_CALIBRATION
    assert kinds(child(geometry, 3)) == BALL_MODELS
    assert kinds(child(child(geometry, 3), 1)) == STRAIGHT_TWO_PHASE
    assert kinds(child(child(geometry, 3), 2)) == STRAIGHT_TWO_PHASE  # three doubles too


def test_tracker_packet_numbers_and_wire_types():
    raw = decode_raw(tracker_packet().SerializeToString())
    assert kinds(raw) == TRACKER_WRAPPER
    frame = child(raw, 3)
    assert kinds(frame) == TRACKED_FRAME
    assert kinds(child(frame, 3)) == TRACKED_BALL
    assert kinds(child(child(frame, 3), 1)) == VECTOR3
    assert kinds(child(frame, 4)) == TRACKED_ROBOT
    assert kinds(child(child(frame, 4), 1)) == ROBOT_ID
    assert [f.text for f in child(child(frame, 4), 1)] == ["3", "2"]  # id 3, BLUE = 2
    assert kinds(child(frame, 5)) == KICKED_BALL


def test_referee_packet_numbers_and_wire_types():
    raw = decode_raw(referee_packet().SerializeToString())
    assert kinds(raw) == REFEREE
    by_number = {f.number: f.text for f in raw if f.kind == VARINT}
    assert by_number[3] == "9"            # sint64 -5, zigzag-encoded
    assert by_number[4] == "16"           # BALL_PLACEMENT_YELLOW
    assert by_number[12] == "9"           # next_command DIRECT_FREE_BLUE
    assert kinds(child(raw, 7)) == TEAM_INFO
    assert kinds(child(raw, 8)) == TEAM_INFO
    assert kinds(child(raw, 9)) == POINT
    event = child(raw, 16)
    assert kinds(event) == {6: MSG, **GAME_EVENT_HEADER}
    assert kinds(child(event, 6)) == {1: VAR, 2: VAR, 3: MSG}
    assert kinds(child(raw, 17)) == {1: MSG, 2: VAR, 3: LEN}


@pytest.mark.parametrize("name", sorted(GAME_EVENT_ONEOF))
def test_game_event_payloads_sit_at_their_documented_oneof_numbers(name):
    raw = decode_raw(_fill_game_event(name).SerializeToString())
    number, type_value = GAME_EVENT_ONEOF[name]
    assert kinds(raw) == {number: MSG, **GAME_EVENT_HEADER}
    assert [f.text for f in raw if f.number == 40] == [str(type_value)]


def test_simulator_command_numbers_and_wire_types():
    raw = decode_raw(simulator_command().SerializeToString())
    assert kinds(raw) == SIMULATOR_COMMAND
    control = child(raw, 1)
    assert kinds(control) == SIMULATOR_CONTROL
    assert kinds(child(control, 1)) == TELEPORT_BALL
    assert kinds(child(control, 2)) == TELEPORT_ROBOT
    config = child(raw, 2)
    assert kinds(config) == SIMULATOR_CONFIG
    assert kinds(child(config, 2)) == ROBOT_SPECS


def test_robot_control_numbers_and_wire_types():
    control = RobotControl()
    local = control.robot_commands.add(id=2, kick_speed=5.0, kick_angle=45.0, dribbler_speed=1e3)
    local.move_command.local_velocity.forward = 1.0
    local.move_command.local_velocity.left = 0.5
    local.move_command.local_velocity.angular = -1.0
    wheels = control.robot_commands.add(id=3)
    w = wheels.move_command.wheel_velocity
    w.front_right, w.back_right, w.back_left, w.front_left = 1.0, 2.0, 3.0, 4.0
    glob = control.robot_commands.add(id=4)
    g = glob.move_command.global_velocity
    g.vel_x, g.vel_y, g.vel_angular = 1.0, 2.0, 3.0
    raw = decode_raw(control.SerializeToString())
    assert kinds(raw) == ROBOT_CONTROL
    commands = [f.fields for f in raw]
    assert kinds(commands[0]) == ROBOT_COMMAND
    assert [kinds(child(c, 2)) for c in commands] == [{2: MSG}, {1: MSG}, {3: MSG}]
    assert kinds(child(child(commands[0], 2), 2)) == MOVE_LOCAL
    assert kinds(child(child(commands[1], 2), 1)) == MOVE_WHEELS
    assert kinds(child(child(commands[2], 2), 3)) == MOVE_LOCAL  # x, y, angular


def test_simulator_answers_numbers_and_wire_types():
    response = SimulatorResponse()
    response.errors.add(code="BAD", message="no such robot")
    raw = decode_raw(response.SerializeToString())
    assert kinds(raw) == SIMULATOR_RESPONSE
    assert kinds(child(raw, 1)) == SIMULATOR_ERROR
    feedback = RobotControlResponse()
    feedback.errors.add(code="BAD", message="no such robot")
    f = feedback.feedback.add(id=1, dribbler_ball_contact=True)
    f.custom.type_url, f.custom.value = "type.googleapis.com/x.Y", b"\x08\x01"
    raw = decode_raw(feedback.SerializeToString())
    assert kinds(raw) == ROBOT_CONTROL_RESPONSE
    assert kinds(child(raw, 2)) == ROBOT_FEEDBACK
    custom = child(child(raw, 2), 3)
    assert kinds(custom) == {1: LEN, 2: MSG}  # Any: type_url, value (a message's bytes)
    assert kinds(child(custom, 2)) == {1: VAR}
