"""Body state in and out of a pymunk space and the space's step, one C call each.

:func:`pymunk.batch.get_space_bodies` / :func:`~pymunk.batch.set_space_bodies` and
:meth:`pymunk.Space.step` do a little Python set-up on every call (a fresh
``pmBatchedData`` struct, an enum lookup, a function address, pymunk's lists of
deferred additions and removals). At 840 Hz with a dozen bodies that set-up costs
more than the C work. :class:`SpaceIO` does it once per layout and then calls the
same C functions (``cpSpaceEachBody`` with pymunk's batched iterators, and
``cpSpaceStep``) with the same arguments, so every number read, written and
integrated is the one the pymunk calls give.

Records come in pymunk's body iteration order (see :func:`pymunk.batch.get_body_layout`);
the caller maps rows to its bodies once (``BODY_ID``) and keeps the layout until the
set of bodies changes.
"""

from __future__ import annotations

import numpy as np
import pymunk
import pymunk.batch as pmb
from pymunk._chipmunk_cffi import ffi, lib


class SpaceIO:
    """Batched reads of ``get_fields`` and writes of ``set_fields`` for every body of
    ``space``, and its step.

    Args:
        space: the pymunk space (its set of bodies must not change while in use).
        get_fields: the fields :meth:`read` returns, one record per body.
        set_fields: the fields :meth:`write` sets from :attr:`out`.
        count: number of bodies (rows).
    """

    def __init__(self, space: pymunk.Space, get_fields: pmb.BodyFields,
                 set_fields: pmb.BodyFields, count: int) -> None:
        self._space = space
        self._count = count
        self._get_stride = pmb.get_body_layout(get_fields).float_stride
        self._get_buf = pmb.Buffer()
        self._get_data = self._batched(get_fields, self._get_buf)
        self._get_iter = ffi.addressof(lib, "pmSpaceBodyGetIteratorFuncBatched")
        self._view: np.ndarray | None = None
        self._view_ptr: object = None
        set_stride = pmb.get_body_layout(set_fields).float_stride
        self.out = np.zeros((count, set_stride))
        """Records :meth:`write` applies, (count, stride) in the set layout; fill in place."""
        self._set_buf = pmb.Buffer()
        self._set_buf.set_float_buf(self.out)
        self._set_data = self._batched(set_fields, self._set_buf)
        self._set_iter = ffi.addressof(lib, "pmSpaceBodySetIteratorFuncBatched")

    @staticmethod
    def _batched(fields: pmb.BodyFields, buf: pmb.Buffer) -> object:
        data = ffi.new("pmBatchedData *")
        data.fields = fields.value
        data.floatArray = buf._float_arr
        data.intArray = buf._int_arr
        return data

    def read(self) -> np.ndarray:
        """Every body's ``get_fields`` as a (count, stride) float64 array.

        The array is a view of pymunk's buffer: valid until the next :meth:`read`.
        """
        buf = self._get_buf
        floats = buf._float_arr
        floats.num = 0
        buf._int_arr.num = 0
        lib.cpSpaceEachBody(self._space._space, self._get_iter, self._get_data)
        if floats.num != self._count * self._get_stride:
            raise RuntimeError("SpaceIO.read: the space's bodies changed; build a new SpaceIO")
        if self._view is None or floats.arr != self._view_ptr:
            self._view_ptr = floats.arr
            self._view = np.frombuffer(ffi.buffer(floats.arr, 8 * floats.num),
                                       dtype=np.float64).reshape(self._count, self._get_stride)
        return self._view

    def write(self) -> None:
        """Apply :attr:`out` to every body (pymunk's ``set_space_bodies``)."""
        floats = self._set_buf._float_arr
        floats.num = 0
        lib.cpSpaceEachBody(self._space._space, self._set_iter, self._set_data)
        floats.num = self.out.size

    def step(self, dt_s: float) -> None:
        """:meth:`pymunk.Space.step` by ``dt_s``: the C step directly while pymunk has
        no deferred work (bodies to check, additions, removals, post-step callbacks);
        otherwise pymunk's own step."""
        space = self._space
        if (space._bodies_to_check or space._add_later or space._remove_later
                or space._post_step_callbacks or space._removed_shapes or space.threaded):
            space.step(dt_s)
            return
        space._locked = True
        try:
            lib.cpSpaceStep(space._space, dt_s)
        finally:
            space._locked = False
        if space._add_later or space._remove_later or space._post_step_callbacks:
            self._finish_deferred()

    def _finish_deferred(self) -> None:
        """What a collision callback deferred during the step (pymunk's tail of step)."""
        space = self._space
        space.add(*space._add_later)
        space._add_later.clear()
        removed = set()
        while space._remove_later:
            obj, _ = space._remove_later.popitem()
            if obj not in removed:
                removed.add(obj)
                space._remove(obj)
        for key in space._post_step_callbacks:
            space._post_step_callbacks[key](space)
        space._post_step_callbacks.clear()


__all__ = ["SpaceIO"]
