"""Match runner, statistics, replay outputs and the match / tournament CLI (experiments/).

One short seeded 6 v 6 match (with log and video) is played once per module
and shared; a second run of the same config checks determinism.
"""

import json
import math

import cv2
import pytest

from experiments.cli import main
from experiments.formation import kickoff_formation
from experiments.match import MatchConfig, run_match, without_wall_time
from experiments.match_stats import (
    MatchStats,
    crosses_goal_mouth,
    direction_error_rad,
    is_goal_target,
)
from experiments.replay import FrameRecord, read_log, render_log
from experiments.tournament import TournamentConfig, run_tournament
from sim2d import Field
from strategy.types import GameEvent

DIV_B = Field.division_b()
SHORT_S = 60.0  # two 30 s halves


def _short_config(tmp_path=None, **kw) -> MatchConfig:
    extra = {}
    if tmp_path is not None:
        extra = {"log": tmp_path / "match.jsonl", "video": tmp_path / "match.mp4"}
    # A seed with goals: they are rare in 60 s (seed 8 had none once kickoffs went
    # sideways and the keeper cleared balls just outside its area).
    return MatchConfig(duration_s=SHORT_S, seed=22, **extra, **kw)


@pytest.fixture(scope="module")
def played(tmp_path_factory):
    """(config, result) of the shared short match, with log and video written."""
    out = tmp_path_factory.mktemp("match")
    cfg = _short_config(out)
    return cfg, run_match(cfg)


# --------------------------------------------------------------------- geometry


def test_goal_target_and_goal_mouth_crossing():
    # Blue attacks +x (goal line x = 4.5 m, mouth |y| <= 0.5 m).
    assert is_goal_target(DIV_B, "blue", (4.5, 0.3))
    assert is_goal_target(DIV_B, "blue", (4.45, -0.5))          # 5 cm in front: tolerated
    assert not is_goal_target(DIV_B, "blue", (4.5, 0.51))       # beside the post
    assert not is_goal_target(DIV_B, "blue", (-4.5, 0.0))       # own goal
    assert not is_goal_target(DIV_B, "blue", (3.0, 0.0))        # a pass
    assert is_goal_target(DIV_B, "yellow", (-4.6, 0.0))
    assert not is_goal_target(DIV_B, "yellow", None)
    # Ball at (3.5, 0) towards +x: on target while |y at x = 4.5| <= 0.5 - 0.0215.
    assert crosses_goal_mouth(DIV_B, "blue", 3.5, 0.0, 4.0, 0.0)
    assert crosses_goal_mouth(DIV_B, "blue", 3.5, 0.0, 4.0, 4.0 * 0.478)   # y = 0.478
    assert not crosses_goal_mouth(DIV_B, "blue", 3.5, 0.0, 4.0, 4.0 * 0.48)
    assert not crosses_goal_mouth(DIV_B, "blue", 3.5, 0.0, -4.0, 0.0)      # away from goal
    assert crosses_goal_mouth(DIV_B, "yellow", -2.0, 0.2, -3.0, -0.1)
    # Direction error: intended +x, ball 2° to the left → +2°.
    err = direction_error_rad((0.0, 0.0), (4.5, 0.0), math.cos(math.radians(2)),
                              math.sin(math.radians(2)))
    assert math.degrees(err) == pytest.approx(2.0, abs=1e-9)
    assert math.isnan(direction_error_rad((0.0, 0.0), (1.0, 0.0), 0.0, 0.0))


def test_match_stats_counts_shots_possession_and_fouls():
    stats = MatchStats(DIV_B, {"blue": "fusion", "yellow": "encoder"})
    a = math.radians(3.0)
    # a shot 3° off, still on target (from x = 2 the ball crosses at y ≈ 0.13 m)
    ev = stats.kick(1.0, "blue", 2, (1.9, 0.0), (2.0, 0.0), (5 * math.cos(a), 5 * math.sin(a)),
                    (4.5, 0.0), 5.0)
    assert ev.kind == "shot" and ev.team == "blue" and ev.robot_id == 2
    # a shot 20° off: off target
    b = math.radians(-20.0)
    stats.kick(2.0, "blue", 2, (1.9, 0.0), (2.0, 0.0), (5 * math.cos(b), 5 * math.sin(b)),
               (4.5, 0.0), 5.0)
    # a pass: a kick, not a shot
    assert stats.kick(3.0, "yellow", 1, (0.0, 0.0), (-0.1, 0.0), (-3.0, 0.0), (-1.0, 1.0),
                      3.0).kind == "kick"
    for _ in range(3):
        stats.frame(in_play=True)        # yellow touched last (the pass)
    stats.touch("blue")
    stats.frame(in_play=True)
    stats.frame(in_play=False)           # not counted
    stats.referee_event(GameEvent(4.0, "foul_crash", "yellow", 3))
    stats.referee_event(GameEvent(5.0, "goal", "blue"))
    blue, yellow = stats.team_stats("blue", 1), stats.team_stats("yellow", 0)
    assert (blue.kicks, blue.shots, blue.shots_on_target, blue.fouls) == (2, 2, 1, 0)
    assert (yellow.kicks, yellow.shots, yellow.fouls) == (1, 0, 1)
    assert blue.shot_direction_errors_deg == pytest.approx((3.0, -20.0), abs=1e-6)
    assert blue.shot_direction_error_deg == pytest.approx(11.5, abs=1e-6)
    assert math.isnan(yellow.shot_direction_error_deg)
    assert (blue.possession, yellow.possession) == (pytest.approx(0.25), pytest.approx(0.75))
    assert [e.kind for e in stats.sorted_events()] == ["shot", "shot", "kick", "foul_crash",
                                                       "goal"]


@pytest.mark.parametrize("field_", [Field.division_b(), Field.division_a()])
def test_kickoff_formation_in_own_half(field_):
    n = field_.team_count_max
    for team, side in (("blue", -1.0), ("yellow", 1.0)):
        poses = kickoff_formation(field_, team, n)
        assert len(poses) == n
        for x, y, _ in poses:
            assert side * x > field_.center_circle_radius_m + 0.09
            assert field_.inside_playing_area(x, y)
        for i in range(n):
            for j in range(i):
                assert math.dist(poses[i][:2], poses[j][:2]) > 0.5


# ------------------------------------------------------------------------ match


def test_short_match_plays_with_shots_and_goals(played):
    _, result = played
    doc = result.to_json()
    shots = sum(doc["stats"][t]["shots"] for t in ("blue", "yellow"))
    goals = doc["score"]["blue"] + doc["score"]["yellow"]
    assert shots >= 2 and goals >= 1
    assert result.sim_time_s >= SHORT_S                    # plus stoppages and half time
    assert result.rejected_actions == 0
    assert {e["kind"] for e in doc["events"]} >= {"goal", "shot"}
    for team in ("blue", "yellow"):
        s = result.stats(team)
        assert 0 <= s.shots_on_target <= s.shots <= s.kicks
        assert s.goals == doc["score"][team]
        assert 0.0 <= s.possession <= 1.0
    assert result.blue.possession + result.yellow.possession <= 1.0 + 1e-9
    # with fusion headings, shots leave within a few degrees of where they are aimed
    errors = [abs(e) for t in ("blue", "yellow") for e in result.stats(t).shot_direction_errors_deg]
    assert 0.0 < sorted(errors)[len(errors) // 2] < 10.0


def test_same_config_same_match(played):
    _, result = played
    again = run_match(_short_config())      # no log / video: they must not change the play
    assert without_wall_time(again.to_json()) == without_wall_time(result.to_json())


def test_json_has_exactly_the_schema(played, tmp_path):
    _, result = played
    doc = json.loads(json.dumps(result.to_json(), allow_nan=False))
    assert set(doc) == {"score", "stats", "events", "sim_time_s", "wall_time_s"}
    assert set(doc["score"]) == {"blue", "yellow"}
    assert set(doc["stats"]) == {"blue", "yellow"}
    for team in ("blue", "yellow"):
        assert set(doc["stats"][team]) >= {"shots", "shots_on_target", "possession", "fouls",
                                           "shot_direction_error_deg"}
        assert set(doc["stats"][team]) - {"shots", "shots_on_target", "possession", "fouls",
                                          "shot_direction_error_deg"} <= {"goals", "kicks"}
    for e in doc["events"]:
        assert set(e) == {"t_s", "kind", "team", "robot_id", "x_m", "y_m", "detail"}
    times = [e["t_s"] for e in doc["events"]]
    assert times == sorted(times)


def test_log_has_one_line_per_frame(played):
    cfg, result = played
    lines = cfg.log.read_text(encoding="utf-8").splitlines()
    assert len(lines) == result.frames
    first, last = json.loads(lines[0]), json.loads(lines[-1])
    assert set(first) == {"frame", "t_s", "robots", "ball", "referee"}
    assert len(first["robots"]) == 12
    assert set(first["robots"][0]) == {"team", "id", "x_m", "y_m", "theta_rad", "theta_est_rad"}
    assert set(first["ball"]) == {"x_m", "y_m", "vx_mps", "vy_mps"}
    assert set(first["referee"]) == {"stage", "command", "blue", "yellow", "time_left_s"}
    assert first["t_s"] == 0.0 and last["frame"] == result.frames - 1
    assert last["t_s"] == pytest.approx(result.sim_time_s, abs=1e-6)
    assert last["referee"]["stage"] == "POST_GAME"
    assert (last["referee"]["blue"], last["referee"]["yellow"]) == result.score
    dt = json.loads(lines[1])["t_s"] - first["t_s"]
    assert dt == pytest.approx(1.0 / 60.0, abs=1e-6)
    # the log reads back
    records = list(read_log(cfg.log))
    assert len(records) == result.frames and isinstance(records[5], FrameRecord)


def test_video_is_readable_with_the_right_frame_count(played, tmp_path):
    cfg, result = played
    expected = (result.frames + cfg.video_every - 1) // cfg.video_every
    cap = cv2.VideoCapture(str(cfg.video))
    assert cap.isOpened()
    count = 0
    while True:
        ok, frame = cap.read()
        if not ok:
            break
        if count == 0:
            assert frame.shape[1] >= 700 and frame.shape[0] >= 500
        count += 1
    fps = cap.get(cv2.CAP_PROP_FPS)
    cap.release()
    assert count == expected
    assert fps == pytest.approx(60.0 / cfg.video_every, abs=0.01)
    # the log replays as a video too (one frame in 20 here, to keep the test short)
    assert render_log(cfg.log, tmp_path / "replay.mp4", DIV_B, every=20) == (
        result.frames + 19) // 20


def test_bad_configs_are_refused():
    with pytest.raises(ValueError, match="duration"):
        MatchConfig(duration_s=0.0)
    with pytest.raises(ValueError, match="mode"):
        MatchConfig(blue_mode="gyro")
    with pytest.raises(ValueError, match="camera"):
        MatchConfig(division="A", vision="camera")
    with pytest.raises(ValueError, match="robots_per_team"):
        MatchConfig(robots_per_team=7)
    with pytest.raises(ValueError, match="seed"):
        MatchConfig(seed=-1)


@pytest.mark.parametrize(("vision", "latency_s"), [("camera", 0.0), ("fast", 2.0 / 60.0)])
def test_navigators_assume_the_world_models_latency(vision, latency_s):
    # The camera world model delivers undelayed frames; the navigators used to assume the
    # fast model's two frames whatever the vision.
    from experiments.match import _Match

    m = _Match(MatchConfig(duration_s=2.0, seed=1, vision=vision))
    assert m.world_model.latency_s == pytest.approx(latency_s, abs=1e-12)
    navs = [n for team in m.teams.values() for n in team.navigators.values()]
    assert len(navs) == 12
    assert all(n.config.latency_s == m.world_model.latency_s for n in navs)


def test_ball_placement_waits_for_a_robot_on_the_spot_then_nudges():
    from experiments.match import _Match
    from experiments.placement import PLACEMENT_WAIT_S

    m = _Match(MatchConfig(duration_s=10.0, seed=1))
    world = m.world
    spot = (world.robot_truth("blue", 0).x_m, world.robot_truth("blue", 0).y_m)  # on the keeper
    world.place_ball(1.0, 1.0)
    waits = round(PLACEMENT_WAIT_S * 60)
    for _ in range(waits):
        m._place_ball(world, spot)
        ball = world.ball_truth()
        assert (ball.x_m, ball.y_m) == (1.0, 1.0)            # waiting for the robot to leave
    m._place_ball(world, spot)
    ball = world.ball_truth()
    d = math.hypot(ball.x_m - spot[0], ball.y_m - spot[1])
    assert 0.09 < d <= 0.15 + 1e-9                           # next to the robot, within the
    assert (ball.vx_mps, ball.vy_mps) == (0.0, 0.0)          # referee's 0.15 m tolerance
    m._place_ball(world, (2.0, -1.0))                        # a free spot: at once, exactly
    ball = world.ball_truth()
    assert (ball.x_m, ball.y_m) == (2.0, -1.0)


# ------------------------------------------------------------------- tournament


def test_tournament_is_deterministic_whatever_jobs():
    docs = []
    for jobs in (1, 2):
        cfg = TournamentConfig(matches=2, blue_mode="fusion", yellow_mode="encoder",
                               duration_s=4.0, seed=11, jobs=jobs)
        docs.append(without_wall_time(run_tournament(cfg).to_json()))
    assert docs[0] == docs[1]
    assert [m["seed"] for m in docs[0]["matches"]] == [11, 12]
    assert docs[0]["summary"]["blue"]["mode"] == "fusion"
    s = docs[0]["summary"]["yellow"]
    assert s["wins"] + s["draws"] + s["losses"] == 2


# -------------------------------------------------------------------------- CLI


def test_cli_errors_exit_2(capsys):
    assert main(["match", "--duration", "0"]) == 2
    assert "--duration" in capsys.readouterr().err
    assert main(["match", "--division", "A", "--vision", "camera"]) == 2
    assert "camera" in capsys.readouterr().err
    assert main(["tournament", "--matches", "0"]) == 2
    with pytest.raises(SystemExit) as exc:
        main(["match", "--blue", "gyro"])
    assert exc.value.code == 2
    with pytest.raises(SystemExit) as exc:
        main(["match", "--vision", "lidar"])
    assert exc.value.code == 2


@pytest.mark.parametrize("option", ["--json", "--log", "--video"])
def test_cli_refuses_unwritable_outputs_before_playing(option, tmp_path, capsys, monkeypatch):
    # An output path that cannot be written used to fail only after the whole match.
    import experiments.match
    import experiments.tournament

    def must_not_run(*args, **kwargs):
        raise AssertionError("the match ran before the output paths were checked")

    monkeypatch.setattr(experiments.match, "run_match", must_not_run)
    monkeypatch.setattr(experiments.tournament, "run_tournament", must_not_run)
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder", encoding="utf-8")
    suffix = {"--json": "m.json", "--log": "m.jsonl", "--video": "m.mp4"}[option]
    bad = str(blocker / "sub" / suffix)                     # its "folder" is a file
    assert main(["match", "--duration", "600", option, bad]) == 2
    err = capsys.readouterr().err
    assert option in err and "not a folder" in err
    folder = tmp_path / ("out." + suffix.split(".")[1])   # the path is a folder
    folder.mkdir()
    assert main(["match", option, str(folder)]) == 2
    assert "is a folder" in capsys.readouterr().err
    if option == "--json":
        assert main(["tournament", "--matches", "2", "--json", bad]) == 2
        assert "--json" in capsys.readouterr().err


def test_cli_match_prints_table_and_writes_json(tmp_path, capsys):
    out = tmp_path / "m.json"
    assert main(["match", "--duration", "6", "--seed", "2", "--yellow", "encoder",
                 "--json", str(out)]) == 0
    text = capsys.readouterr().out
    for word in ("shots", "shots on target", "possession", "fouls", "shot-direction error",
                 "blue (fusion)", "(encoder) yellow"):
        assert word in text
    doc = json.loads(out.read_text(encoding="utf-8"))
    assert set(doc) == {"score", "stats", "events", "sim_time_s", "wall_time_s"}
