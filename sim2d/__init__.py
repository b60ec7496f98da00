"""sim2d: a pymunk field simulator standing in for real robots.

One integer clock at 840 Hz (:mod:`sim2d.clock`), field geometry
(:mod:`sim2d.field`) and sensor models (:mod:`sim2d.sensors`).
"""

from sim2d.field import Field

__all__ = ["Field"]
