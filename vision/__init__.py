"""Overhead-camera vision: robots and balls seen in images, as a team's vision runs beside a field.

Vision sees only what a real camera gives it: images (a still, a video, a
frame) and a camera calibration. It never reads the simulator's state; a
rendered video and a recorded one are the same to it, and ground truth only
enters in :mod:`vision.evaluate`, read from a file.

Modules, in the order data flows through them:

* the league's facts: :mod:`~vision.field` (field, goals, defense areas, ball,
  robots, teams), :mod:`~vision.pattern` (the SSL standard pattern and its IDs);
* the camera: :mod:`~vision.calibration` (model and YAML file),
  :mod:`~vision.camera_fit` (fitting it to checkerboard images and field points);
* colours: :mod:`~vision.colors` (classes, profile, classification),
  :mod:`~vision.color_autocal` (a profile fitted to one frame), :mod:`~vision.color_lut`;
* detection: :mod:`~vision.blobs` → :mod:`~vision.detect`, in the stage list of
  :mod:`~vision.pipeline`; :mod:`~vision.types` holds what the stages hand on;
  :mod:`~vision.rejects` says what they left out and why, :mod:`~vision.draw` draws it
  all for a person to check;
* over time: :mod:`~vision.tracker` (one filter per robot), :mod:`~vision.track`
  (a whole video through pipeline and tracker);
* files and checks: :mod:`~vision.io` (video, pose and truth CSV),
  :mod:`~vision.evaluate` (against ground truth), :mod:`~vision.bench`.

Imports (DESIGN.md §8, asserted by ``tests/test_layering.py``): vision may
import :mod:`robot_ctrl` (and, once it exists, ``sslproto``), never ``sim2d``,
``strategy`` or ``experiments``; sim2d and strategy import vision for the shared
facts. Its command line lives in :mod:`experiments.cli.vision`.
"""
