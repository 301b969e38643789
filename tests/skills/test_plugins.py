"""Skill plug-ins: a real distribution with an entry point, built and installed in tmp_path, and
`--skills module:attribute`; a bad plug-in stops start-up naming it."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from types import SimpleNamespace

import pytest
from executive_pb.executive.v1 import skill_catalog_pb2 as cat
from executive_pb.executive.v1 import skill_catalog_pb2_grpc as cat_grpc
from google.protobuf.message import Message

from executive.client import ExecutiveClient
from skills import Skill, SkillContext, SkillRegistry, builtin, builtin_skills, testing
from skills.plugins import PluginError, register_plugins
from tests.conftest import task, tree
from tests.trees import blackboard, op_state, seq

ROOT = Path(__file__).resolve().parents[2]

PLUGIN = """
from google.protobuf import wrappers_pb2
from skills import Skill


class Reverse(Skill):
    id = "acme.reverse"
    description = "Returns its text reversed."
    parameter_type = wrappers_pb2.StringValue
    return_type = wrappers_pb2.StringValue

    async def execute(self, parameters, context):
        return wrappers_pb2.StringValue(value=parameters.value[::-1])


class Shout(Skill):
    id = "acme.shout"
    parameter_type = wrappers_pb2.StringValue
    return_type = wrappers_pb2.StringValue

    async def execute(self, parameters, context):
        return wrappers_pb2.StringValue(value=parameters.value.upper())


class Whisper(Shout):
    id = "acme.whisper"


def more():
    return [Shout(), Whisper()]
"""

PYPROJECT = """
[build-system]
requires = ["setuptools>=61"]
build-backend = "setuptools.build_meta"

[project]
name = "acme-skills"
version = "1.0"

[project.entry-points."executive.skills"]
reverse = "acme_skills:Reverse"
"""


@pytest.fixture(scope="module")
def plugin_site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The distribution `acme-skills`, built from source and installed into a directory of its
    own (`pip install --target`): the test venv stays as it was."""
    base = tmp_path_factory.mktemp("plugin")
    src = base / "src"
    (src / "acme_skills").mkdir(parents=True)
    (src / "acme_skills" / "__init__.py").write_text(PLUGIN)
    (src / "pyproject.toml").write_text(PYPROJECT)
    site = base / "site"
    install = subprocess.run(
        [sys.executable, "-m", "pip", "install", "-q", "--no-build-isolation", "--no-deps",
         "--no-index", "--target", str(site), str(src)],
        capture_output=True, text=True, timeout=120, cwd=base,
    )  # fmt: skip
    assert install.returncode == 0, install.stderr
    assert (site / "acme_skills-1.0.dist-info" / "entry_points.txt").exists()
    return site


def _serve(tmp_path: Path, site: Path, *extra: str) -> subprocess.Popen[str]:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(site), str(ROOT)]))
    return subprocess.Popen(
        [sys.executable, "-m", "executive.cli", "serve", "--db", str(tmp_path / "p.db"),
         "--listen", "127.0.0.1:0", "--no-sim", *extra],
        cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


@pytest.fixture
def served(tmp_path: Path, plugin_site: Path) -> Iterator[ExecutiveClient]:
    server = _serve(tmp_path, plugin_site, "--skills", "acme_skills:more")
    line = server.stdout.readline()  # type: ignore[union-attr]
    assert "serving on" in line, line + server.stderr.read()  # type: ignore[union-attr]
    address = line.split("serving on ")[1].split()[0]
    client = ExecutiveClient(address)
    yield client
    client.close()
    server.terminate()
    assert server.wait(timeout=20) == 0
    server.stdout.close()  # type: ignore[union-attr]
    server.stderr.close()  # type: ignore[union-attr]


def _string(value: str) -> str:
    return f'[type.googleapis.com/google.protobuf.StringValue] {{ value: "{value}" }}'


def test_installed_plugin_is_in_the_catalog_and_runs(served: ExecutiveClient) -> None:
    stub = cat_grpc.SkillCatalogStub(served.channel)
    skills = {s.id: s for s in stub.ListSkills(cat.ListSkillsRequest()).skills}
    assert {"acme.reverse", "acme.shout", "acme.whisper", "executive.noop"} <= set(skills)
    reverse = skills["acme.reverse"]
    assert reverse.description == "Returns its text reversed."
    assert reverse.parameter_type == reverse.return_type == "google.protobuf.StringValue"
    assert [f.name for f in reverse.descriptors.file] == ["google/protobuf/wrappers.proto"]

    into = 'return_value_name: "{}"'.format
    text = "root " + seq(
        task("acme.reverse", params=_string("abc"), name="r", extra=into("rev")),
        task("acme.shout", params=_string("abc"), name="s", extra=into("loud")),
    )
    op = served.create(tree(text))
    served.start(op.name)
    op = served.wait_stopped(op.name, timeout=20)
    assert op_state(op) == "SUCCEEDED", op
    assert blackboard(SimpleNamespace(client=served), op) == {"rev": "cba", "loud": "ABC"}


def test_bad_plugin_stops_start_up_naming_it(tmp_path: Path, plugin_site: Path) -> None:
    server = _serve(tmp_path, plugin_site, "--skills", "acme_skills:Reverse")  # twice
    out, err = server.communicate(timeout=60)
    assert server.returncode == 4, out + err
    err = " ".join(err.split())  # rich wraps long lines
    assert "acme_skills:Reverse" in err and "'acme.reverse' is already registered" in err
    assert "serving on" not in out


class _Untyped(Skill):
    id = "tests.untyped"
    parameter_type = "google.protobuf.StringValue"  # type: ignore[assignment]

    async def execute(self, parameters: Message | None, context: SkillContext) -> None:
        return None


def _register(*references: str) -> SkillRegistry:
    registry = SkillRegistry(builtin_skills())
    register_plugins(registry, references, installed=False)
    return registry


LOG_INSTANCE = builtin.LogSkill()


@pytest.mark.parametrize(
    ("reference", "expected"),
    [
        ("tests.skills.test_plugins:_Untyped", "parameter_type that is not a protobuf message"),
        ("no_such_module_xyz:Skill", "cannot import no_such_module_xyz: ModuleNotFoundError"),
        ("skills.builtin:Nope", "skills.builtin has no attribute Nope"),
        ("skills.builtin", "expected module:attribute"),
        ("skills.builtin:SkillError", "SkillError is not a Skill"),
        ("skills.builtin:NoopSkill", "'executive.noop' is already registered"),
        ("skills.builtin:FAIL_REQUESTED", "gives int, not skills"),
    ],
)
def test_bad_references_are_refused_with_their_name(reference: str, expected: str) -> None:
    with pytest.raises(PluginError) as err:
        _register(reference)
    assert reference in str(err.value) and expected in str(err.value)


def test_a_class_an_instance_and_a_factory() -> None:
    registry = SkillRegistry()
    register_plugins(
        registry,
        ["skills.builtin:NoopSkill", "tests.skills.test_plugins:LOG_INSTANCE",
         "skills.testing:test_skills"],
        installed=False,
    )  # fmt: skip
    from_factory = [skill.id for skill in testing.test_skills()]
    assert len(from_factory) > 1
    assert registry.ids() == sorted(["executive.log", "executive.noop", *from_factory])
    assert registry.get("executive.log") is LOG_INSTANCE
