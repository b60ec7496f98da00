"""Building the C controller's host binding (cffi, API mode).

Used twice: by ``pip install`` (``setup.py`` names :func:`ffibuilder_double` and
:func:`ffibuilder_float32` in ``cffi_modules``, which build the extensions
``sim2d._rc_double`` and ``sim2d._rc_float32``), and by :func:`sim2d.firmware.build`
at run time for other options (a config header compiled in, another wheel count, or
sources changed since the install). It imports nothing of sim2d, so the installer can
run it on its own with only the standard library, ``robot_ctrl.c`` and cffi.

The firmware sources are compiled with the firmware's own flags
(:data:`robot_ctrl.c.COMPILE_FLAGS`: C99, no FMA contraction, warnings as errors) into
objects that the extension links; the cffi wrapper itself gets only
``-ffp-contract=off``. Every build carries :func:`digest` of its sources and options
(``rc_build_digest()``), so a stale installed build is never used.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

try:
    import robot_ctrl.c as rc_c
except ImportError:  # run by the installer from the source tree
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    import robot_ctrl.c as rc_c

PRECISIONS = ("double", "float32")
"""Real types of the C build: host double (exact) or float32 (the robot's)."""

INSTALLED_WHEELS = 8
"""``RC_MAX_WHEELS`` of the builds ``pip install`` makes."""

_BEGIN = "/* --- cffi:begin"
_END = "/* --- cffi:end --- */"


def check_precision(precision: str) -> None:
    """ValueError unless ``precision`` is one of :data:`PRECISIONS`."""
    if precision not in PRECISIONS:
        raise ValueError(f"precision: must be one of {', '.join(PRECISIONS)}, got {precision!r}")


def find_compiler() -> str | None:
    """The C compiler a build uses (``$CC``, ``cc``, ``gcc`` or ``clang``), or None."""
    for name in (os.environ.get("CC", ""), "cc", "gcc", "clang"):
        if name:
            found = shutil.which(name.split()[0])
            if found:
                return found
    return None


def cdef_text(precision: str, max_wheels: int = 8, with_config: bool = False) -> str:
    """The declarations of ``rc.h`` that the binding sees (between its cffi markers)."""
    check_precision(precision)
    text = (rc_c.SOURCE_DIR / rc_c.HEADER).read_text(encoding="utf-8")
    start = text.index(_BEGIN)
    start = text.index("\n", start) + 1
    body = text[start:text.index(_END)]
    real = "double" if precision == "double" else "float"
    body = body.replace("RC_MAX_WHEELS", str(int(max_wheels)))
    extra = "void rc_config_params(rc_params *out);\n" if with_config else ""
    return f"typedef {real} rc_real;\n{body}{extra}const char *rc_build_digest(void);\n"


def digest(precision: str, max_wheels: int, header: str) -> str:
    """A hash of the sources, the options and the compiled-in config header."""
    h = hashlib.sha256()
    for path in (rc_c.SOURCE_DIR / rc_c.HEADER, *rc_c.source_paths()):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    h.update(f"{precision}|{max_wheels}|{rc_c.COMPILE_FLAGS}|".encode())
    h.update(header.encode())
    return h.hexdigest()[:16]


def defines(precision: str, max_wheels: int) -> list[str]:
    """The ``-D`` flags of a build."""
    return [f"-DRC_MAX_WHEELS={max_wheels}"] + (["-DRC_DOUBLE"] if precision == "double"
                                                else [])


def compile_objects(precision: str, max_wheels: int, out_dir: Path) -> list[str]:
    """Compile every firmware source with the firmware's flags; the object paths.

    Raises:
        RuntimeError: no C compiler, or a source does not compile.
    """
    cc = find_compiler()
    if cc is None:
        raise RuntimeError("no C compiler found (set $CC, or install gcc or clang)")
    objects = []
    for src in rc_c.source_paths():
        obj = out_dir / (src.stem + ".o")
        cmd = [cc, *rc_c.COMPILE_FLAGS, "-O2", "-fPIC", *defines(precision, max_wheels),
               "-I", str(rc_c.SOURCE_DIR), "-c", str(src), "-o", str(obj)]
        done = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if done.returncode != 0:
            raise RuntimeError(f"compiling {src.name} failed:\n{done.stderr}")
        objects.append(str(obj))
    return objects


def make_ffibuilder(module_name: str, precision: str, max_wheels: int, out_dir: Path,
                    config_header: str = "") -> Any:
    """A cffi ``FFI`` with the binding's declarations and source, objects compiled.

    ``config_header`` (the text of an ``rc_config.h``) adds
    ``rc_config_params(rc_params *out)``, which copies ``RC_CONFIG_INIT``.
    """
    import cffi  # a build-time dependency

    check_precision(precision)
    objects = compile_objects(precision, max_wheels, out_dir)
    tag = digest(precision, max_wheels, config_header)
    source = ('#include "rc.h"\n'
              f'const char *rc_build_digest(void) {{ return "{tag}"; }}\n')
    include_dirs = [str(rc_c.SOURCE_DIR)]
    if config_header:
        cfg_dir = out_dir / "config"
        cfg_dir.mkdir(exist_ok=True)
        (cfg_dir / "rc_config.h").write_text(config_header, encoding="utf-8")
        include_dirs.insert(0, str(cfg_dir))
        source += ('#include "rc_config.h"\n'
                   "void rc_config_params(rc_params *out)\n"
                   "{\n    static const rc_params cfg = RC_CONFIG_INIT;\n    *out = cfg;\n}\n")
    ffi = cffi.FFI()
    ffi.cdef(cdef_text(precision, max_wheels, with_config=bool(config_header)))
    ffi.set_source(
        module_name, source, include_dirs=include_dirs, extra_objects=objects,
        libraries=["m"],
        define_macros=[("RC_MAX_WHEELS", str(max_wheels))]
        + ([("RC_DOUBLE", None)] if precision == "double" else []),
        extra_compile_args=["-ffp-contract=off"])
    return ffi


def _installed(precision: str) -> Any:
    out_dir = Path(tempfile.mkdtemp(prefix=f"smallsize-rc-{precision}-"))
    return make_ffibuilder(f"sim2d._rc_{precision}", precision, INSTALLED_WHEELS, out_dir)


def ffibuilder_double() -> Any:
    """The installed double build, ``sim2d._rc_double`` (for ``cffi_modules``)."""
    return _installed("double")


def ffibuilder_float32() -> Any:
    """The installed float32 build, ``sim2d._rc_float32`` (for ``cffi_modules``)."""
    return _installed("float32")
