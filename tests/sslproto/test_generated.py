"""The checked-in generated modules are exactly what the pinned generator makes of our
.proto files (regenerated into a temporary folder, compared byte for byte), and they
load with the installed protobuf runtime."""

from __future__ import annotations

import importlib
import importlib.metadata
import re
from pathlib import Path

import pytest

from sslproto import generate

pytest.importorskip("grpc_tools", reason="grpcio-tools (the test extra) generates the code")


def test_the_generator_is_the_pinned_one():
    pinned = generate.GENERATOR.split("==")[1]
    assert importlib.metadata.version("grpcio-tools") == pinned, (
        f"the checked-in code comes from {generate.GENERATOR}; install it "
        "(pip install -e '.[test]') or regenerate with python -m sslproto.generate")


def test_regenerating_gives_the_checked_in_files_byte_for_byte(tmp_path):
    fresh = generate.generate(tmp_path)
    assert len(fresh) == 2 * len(generate.proto_files()) == 30
    for f in fresh:
        checked_in = generate.PACKAGE_DIR / f.name
        assert checked_in.read_bytes() == f.read_bytes(), f.name
    on_disk = sorted(p.name for p in generate.PACKAGE_DIR.glob("*_pb2.py*"))
    assert on_disk == sorted(generate.generated_names())


def test_generated_modules_import_each_other_as_a_package():
    for proto in generate.proto_files():
        text = (generate.PACKAGE_DIR / f"{proto.stem}_pb2.py").read_text(encoding="utf-8")
        pb2_imports = re.findall(r"^.*import \w+_pb2\b.*$", text, flags=re.MULTILINE)
        sources = {line.split()[1] for line in pb2_imports}
        assert sources <= {"sslproto", "google.protobuf"}, (proto, pb2_imports)
        module = importlib.import_module(f"sslproto.{proto.stem}_pb2")
        assert module.DESCRIPTOR.name == f"sslproto/{proto.name}"


def test_gencode_version_matches_the_runtime_floor_of_pyproject():
    text = (generate.PACKAGE_DIR / "ssl_vision_wrapper_pb2.py").read_text(encoding="utf-8")
    gencode = re.search(r"# Protobuf Python Version: (\S+)", text).group(1)
    pyproject = (Path(generate.ROOT) / "pyproject.toml").read_text(encoding="utf-8")
    major = int(gencode.split(".")[0])
    assert f'"protobuf>={gencode},<{major + 1}"' in pyproject, gencode
