"""Build step of ``pip install``: the C controller's host binding (cffi API mode).

Everything else is declared in pyproject.toml. The two extensions, ``sim2d._rc_double``
and ``sim2d._rc_float32``, are built by ``sim2d/firmware_build.py`` with the firmware's
own compiler flags; installing therefore needs a C compiler (gcc or clang) and the
Python headers.
"""

from setuptools import setup

setup(cffi_modules=["sim2d/firmware_build.py:ffibuilder_double",
                    "sim2d/firmware_build.py:ffibuilder_float32"])
