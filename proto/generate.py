"""Regenerate the Python code for every .proto under proto/ (one command: `make proto`).

Generated modules live beside their sources in `proto/executive_pb/` and import as
`executive_pb.…`, so they never claim the top-level names `intrinsic`, `google` or `proto`.
`--check` regenerates into a temporary folder and fails if the checked-in output differs.
"""

from __future__ import annotations

import argparse
import filecmp
import shutil
import sys
import tempfile
from pathlib import Path

import grpc_tools
from grpc_tools import protoc

PROTO_ROOT = Path(__file__).resolve().parent
GENERATED_SUFFIXES = ("_pb2.py", "_pb2.pyi", "_pb2_grpc.py")


def _googleapis_include(overlay: Path) -> list[str]:
    """Include dirs for googleapis-common-protos, exposing operations.proto under its usual path."""
    import google.longrunning

    longrunning = Path(google.longrunning.__path__[0])
    site = longrunning.parent.parent
    target = overlay / "google" / "longrunning" / "operations.proto"
    target.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy(longrunning / "operations_proto.proto", target)
    return [str(overlay), str(site)]


def generate(out_dir: Path) -> None:
    sources = sorted(str(p.relative_to(PROTO_ROOT)) for p in PROTO_ROOT.rglob("*.proto"))
    well_known = Path(grpc_tools.__file__).parent / "_proto"
    with tempfile.TemporaryDirectory() as overlay:
        includes = [str(PROTO_ROOT), str(well_known), *_googleapis_include(Path(overlay))]
        args = ["protoc", *(f"-I{i}" for i in includes)]
        args += [f"--python_out={out_dir}", f"--pyi_out={out_dir}", f"--grpc_python_out={out_dir}"]
        if protoc.main([*args, *sources]) != 0:
            raise SystemExit("protoc failed")
    for package in {p.parent for p in out_dir.rglob("*_pb2.py")}:
        while package != out_dir:
            (package / "__init__.py").touch()
            package = package.parent


def _generated(root: Path) -> dict[str, Path]:
    return {
        str(p.relative_to(root)): p
        for p in root.rglob("*")
        if p.name.endswith(GENERATED_SUFFIXES) or p.name == "__init__.py"
    }


def check() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        fresh = Path(tmp)
        generate(fresh)
        want, have = _generated(fresh), _generated(PROTO_ROOT)
        stale = sorted(
            k
            for k in want.keys() | have.keys()
            if k not in want or k not in have or not filecmp.cmp(want[k], have[k], shallow=False)
        )
    for name in stale:
        print(f"stale generated file: proto/{name}", file=sys.stderr)
    if stale:
        print("run `make proto` and commit the result", file=sys.stderr)
    return 1 if stale else 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--check", action="store_true", help="fail if checked-in code is stale")
    if parser.parse_args().check:
        return check()
    generate(PROTO_ROOT)
    return 0


if __name__ == "__main__":
    sys.exit(main())
