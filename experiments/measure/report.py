"""The measurement written out: the measure.json document and the printed table.

Degrees and mm appear here only; everything upstream is SI (m, s, rad).
"""

from __future__ import annotations

import math

from experiments.measure.config import MeasureConfig
from experiments.measure.measurement import Measurement
from experiments.measure.track import VideoTrack
from robot_ctrl.angles import wrap

SCHEMA = "smallsize.measure/1"
"""Value of measure.json's ``schema`` key (bumped when a key changes meaning)."""


def _num(value: float, digits: int = 4) -> float | None:
    """A JSON number (None for NaN / inf)."""
    return round(float(value), digits) if math.isfinite(value) else None


def _deg(value_rad: float, digits: int = 4) -> float | None:
    return _num(math.degrees(value_rad), digits)


def measurement_document(vt: VideoTrack, m: Measurement, config: MeasureConfig,
                         video: str, calibration: str,
                         files: dict[str, str] | None = None) -> dict:
    """The measure.json document (schema :data:`SCHEMA`; degrees, metres, seconds).

    Keys: ``schema``, ``video``, ``calibration``, ``robot`` {team, id}, ``video_info``
    {fps, frames, skipped_frames, duration_s, frames_seen, seen_fraction}, ``kind``,
    ``kind_requested``, ``config`` (every threshold, SI, rates also in degrees),
    ``still_segments`` [{index, start_s, end_s, first_frame, last_frame, samples,
    mean_start_s, mean_end_s, mean_samples, outliers, x_m, y_m, theta_deg (absolute, wrapped),
    heading_deg (relative to segment 0, unwrapped), heading_std_deg, position_std_mm}],
    ``turns`` (null, or {relative_to, rows [{segment, target_deg, turn_deg, error_deg}],
    mean_error_deg, mean_abs_error_deg, matched, unmatched_segments,
    unmatched_targets_deg}), ``straight`` (null, or {initial_heading_deg, initial_x_m,
    initial_y_m, line {x_m, y_m, direction_deg}, length_m, max_abs_heading_error_deg,
    rms_heading_error_deg, max_abs_lateral_m, rms_lateral_m, max_abs_start_lateral_m,
    rms_start_lateral_m}), ``gaps`` [[before_s, after_s]], ``warnings``, ``files``,
    ``wall_time_s``, ``wall_s_per_video_s``. Unknown numbers are null.
    """
    segs = []
    for s in m.segments:
        p = s.pose
        segs.append({
            "index": s.index, "start_s": _num(s.start_s), "end_s": _num(s.end_s),
            "first_frame": s.first_frame, "last_frame": s.last_frame, "samples": s.samples,
            "mean_start_s": _num(p.start_s), "mean_end_s": _num(p.end_s),
            "mean_samples": p.samples, "outliers": p.rejected,
            "x_m": _num(p.x_m, 5), "y_m": _num(p.y_m, 5),
            "theta_deg": _deg(wrap(p.theta_rad)), "heading_deg": _deg(s.heading_rad),
            "heading_std_deg": _deg(p.heading_std_rad),
            "position_std_mm": _num(1000.0 * p.position_std_m, 3)})
    turns = None
    if m.turns is not None:
        t = m.turns
        turns = {
            "relative_to": t.relative_to,
            "rows": [{"segment": r.segment, "target_deg": _deg(r.target_rad),
                      "turn_deg": _deg(r.turn_rad), "error_deg": _deg(r.error_rad)}
                     for r in t.rows],
            "mean_error_deg": _deg(t.mean_error_rad),
            "mean_abs_error_deg": _deg(t.mean_abs_error_rad),
            "matched": t.matched,
            "unmatched_segments": list(t.unmatched_segments),
            "unmatched_targets_deg": [_deg(v) for v in t.unmatched_targets_rad]}
    straight = None
    if m.straight is not None:
        s = m.straight
        straight = {
            "initial_heading_deg": _deg(wrap(s.initial_heading_rad)),
            "initial_x_m": _num(s.initial_x_m, 5), "initial_y_m": _num(s.initial_y_m, 5),
            "line": {"x_m": _num(s.line_x_m, 5), "y_m": _num(s.line_y_m, 5),
                     "direction_deg": _deg(s.line_direction_rad)},
            "length_m": _num(s.length_m, 5),
            "max_abs_heading_error_deg": _deg(s.max_abs_heading_error_rad),
            "rms_heading_error_deg": _deg(s.rms_heading_error_rad),
            "max_abs_lateral_m": _num(s.max_abs_lateral_m, 6),
            "rms_lateral_m": _num(s.rms_lateral_m, 6),
            "max_abs_start_lateral_m": _num(s.max_abs_start_lateral_m, 6),
            "rms_start_lateral_m": _num(s.rms_start_lateral_m, 6)}
    cfg: dict[str, float | int | None] = {
        name: (_num(value, 9) if isinstance(value, float) else value)
        for name, value in ((n, getattr(config, n)) for n in config.__dataclass_fields__)}
    cfg["max_yaw_rate_deg_s"] = _deg(config.max_yaw_rate_rad_s, 9)
    cfg["straight_max_heading_span_deg"] = _deg(config.straight_max_heading_span_rad, 9)
    seen = len(vt.track)
    return {
        "schema": SCHEMA,
        "video": video, "calibration": calibration,
        "robot": {"team": vt.team, "id": vt.robot_id},
        "video_info": {"fps": vt.fps, "frames": vt.frames, "skipped_frames": vt.skipped_frames,
                       "duration_s": _num(vt.duration_s), "frames_seen": seen,
                       "seen_fraction": _num(seen / vt.frames if vt.frames else math.nan)},
        "kind": m.kind, "kind_requested": m.kind_requested,
        "config": cfg,
        "still_segments": segs,
        "turns": turns,
        "straight": straight,
        "gaps": [[_num(a), _num(b)] for a, b in m.gaps],
        "warnings": list(m.warnings),
        "files": dict(files or {}),
        "wall_time_s": _num(vt.wall_time_s, 3),
        "wall_s_per_video_s": _num(vt.wall_time_s / vt.duration_s if vt.duration_s > 0
                                   else math.nan, 3),
    }


def format_report(vt: VideoTrack, m: Measurement, config: MeasureConfig) -> str:
    """The stdout table: video summary, still segments, turns or the straight run."""
    seen = len(vt.track)
    lines = [f"{vt.team} {vt.robot_id}: seen in {seen} of {vt.frames} frames "
             f"({100.0 * seen / max(1, vt.frames):.1f} %), {vt.skipped_frames} skipped, "
             f"{vt.fps:g} fps, {vt.duration_s:.2f} s; kind {m.kind}"
             + (" (auto)" if m.kind_requested == "auto" else ""),
             "",
             f"still segments (speed ≤ {1000 * config.max_speed_mps:g} mm/s, yaw rate ≤ "
             f"{math.degrees(config.max_yaw_rate_rad_s):g} °/s, ≥ {config.min_duration_s:g} s):"]
    if m.segments:
        lines.append(f"{'#':>3} {'start s':>8} {'end s':>8} {'frames':>6} {'x m':>8} "
                     f"{'y m':>8} {'theta °':>8} {'heading °':>10} {'std °':>6}")
        for s in m.segments:
            p = s.pose
            lines.append(f"{s.index:>3} {s.start_s:8.3f} {s.end_s:8.3f} {s.samples:>6} "
                         f"{p.x_m:8.4f} {p.y_m:8.4f} {math.degrees(wrap(p.theta_rad)):8.2f} "
                         f"{math.degrees(s.heading_rad):10.2f} "
                         f"{math.degrees(p.heading_std_rad):6.2f}")
    else:
        lines.append("  none")
    if m.turns is not None:
        t = m.turns
        what = ("heading of still segment k minus segment 0" if t.relative_to == "first"
                else "heading of still segment k minus segment k-1")
        lines += ["", f"turns against targets (turn = {what}; error = turn - target):",
                  f"{'segment':>8} {'target °':>9} {'turn °':>9} {'error °':>8}"]
        for r in t.rows:
            lines.append(f"{r.segment:>8} {math.degrees(r.target_rad):9.2f} "
                         f"{math.degrees(r.turn_rad):9.2f} {math.degrees(r.error_rad):8.2f}")
        for k in t.unmatched_segments:
            lines.append(f"{k:>8} {'—':>9} {math.degrees(m.segments[k].heading_rad):9.2f} "
                         f"{'unmatched':>9}")
        for v in t.unmatched_targets_rad:
            lines.append(f"{'—':>8} {math.degrees(v):9.2f} {'—':>9} {'unmatched':>9}")
        if t.rows:
            lines.append(f"mean error {math.degrees(t.mean_error_rad):.2f}°, mean |error| "
                         f"{math.degrees(t.mean_abs_error_rad):.2f}°")
    if m.straight is not None:
        s = m.straight
        lines += ["", f"straight run: {s.length_m:.3f} m along "
                  f"{math.degrees(s.line_direction_rad):.2f}°, initial heading "
                  f"{math.degrees(wrap(s.initial_heading_rad)):.2f}°",
                  f"{'':<34} {'max |.|':>9} {'RMS':>9}",
                  f"{'heading error vs initial, °':<34} "
                  f"{math.degrees(s.max_abs_heading_error_rad):9.2f} "
                  f"{math.degrees(s.rms_heading_error_rad):9.2f}",
                  f"{'lateral from best-fit line, mm':<34} {1000 * s.max_abs_lateral_m:9.2f} "
                  f"{1000 * s.rms_lateral_m:9.2f}",
                  f"{'lateral from start line, mm':<34} "
                  f"{1000 * s.max_abs_start_lateral_m:9.2f} {1000 * s.rms_start_lateral_m:9.2f}"]
    if m.warnings:
        lines.append("")
        lines += [f"warning: {w}" for w in m.warnings]
    return "\n".join(lines)
