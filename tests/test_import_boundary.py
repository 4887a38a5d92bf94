"""The layers' import boundaries (docs/ARCHITECTURE.md, "Import graph").

The library plans a grasp without the harness's simulator, decomposition or viewer: in a fresh
interpreter, ``plan_grasp`` on a small mesh leaves them out of ``sys.modules``. And the source
imports one way only, ``handlegrasp <- envs <- benchmarks``, the command line excepted.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path
from types import ModuleType

REPO = Path(__file__).resolve().parents[1]
#: what planning must never load: the simulator, its suite, the decomposition, the viewer, the
#: cluster, and the two layers above the library
NEVER_FOR_PLANNING = ("mujoco", "dm_control", "dm_env", "coacd", "rerun", "ray", "envs",
                      "benchmarks")
TIMEOUT = 300  # s: a subprocess that loads numpy, scipy and trimesh on a loaded 2-core machine

_PLAN = """
import json, sys
import trimesh
import handlegrasp

mesh = trimesh.creation.box((0.06, 0.04, 0.10)).subdivide().subdivide()
plan = handlegrasp.plan_grasp(mesh, fingers=4, mu=0.5, seed=0)
print(json.dumps({"contacts": plan.contacts.shape, "modules": sorted(sys.modules)}))
"""


def _graph_tool() -> ModuleType:
    path = REPO / "tools" / "import_graph.py"
    spec = importlib.util.spec_from_file_location("import_graph", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_plan_grasp_never_imports_the_harness_or_its_tools() -> None:
    out = subprocess.run([sys.executable, "-c", _PLAN], capture_output=True, text=True,
                         check=True, cwd=REPO, timeout=TIMEOUT)
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result["contacts"] == [4, 3]  # it did plan
    loaded = {name.split(".")[0] for name in result["modules"]}
    assert "handlegrasp" in loaded and "trimesh" in loaded
    assert not loaded & set(NEVER_FOR_PLANNING), sorted(loaded & set(NEVER_FOR_PLANNING))


def test_the_source_imports_one_way() -> None:
    graph = _graph_tool().graph(depth=1)
    up = {(a, b): modules for (a, b), modules in graph.items()
          if (a, b) in {("handlegrasp", "envs"), ("handlegrasp", "benchmarks"),
                        ("envs", "benchmarks")}}
    # only the command line reaches up, and only inside its subcommands (lazily)
    for (a, b), modules in up.items():
        assert set(modules) == {"handlegrasp.cli"}, (a, b, modules)
        assert all(modules.values()), (a, b, "handlegrasp.cli imports it at module level")
    assert ("envs", "benchmarks") not in up
    assert ("handlegrasp", "mujoco") not in graph and ("handlegrasp", "dm_control") not in graph


#: the pipeline layer of the library: it assembles the stages and the choice, nothing below
#: it imports it
PIPELINE_LAYER = ("handlegrasp.analysis", "handlegrasp.pipeline", "handlegrasp.plan",
                  "handlegrasp.cli", "handlegrasp.viz")
#: the stages the analysis runs before the choice: they know nothing of the network
STAGES = ("handlegrasp.mesh", "handlegrasp.bodies", "handlegrasp.frame",
          "handlegrasp.segmentation", "handlegrasp.superquadric", "handlegrasp.coding",
          "handlegrasp.parts")


def test_the_network_package_runs_no_pipeline() -> None:
    # handle/ is the network, the choice rules, the weights and training: the analysis that
    # runs the stages and calls the choice lives above it (docs/ARCHITECTURE.md, "Layers")
    graph = _graph_tool().graph(depth=2)
    up = {b: modules for (a, b), modules in graph.items()
          if a == "handlegrasp.handle" and b in PIPELINE_LAYER}
    assert not up, up
    below = {(a, b): modules for (a, b), modules in graph.items()
             if a in STAGES and (b == "handlegrasp.handle" or b in PIPELINE_LAYER)}
    assert not below, below
    assert "handlegrasp.pipeline" in graph[("handlegrasp.pipeline", "handlegrasp.analysis")]


def test_the_graph_tool_sees_known_edges() -> None:
    # guards the test above against a tool that finds nothing
    graph = _graph_tool().graph(depth=1)
    assert "envs.scene" in graph[("envs", "mujoco")]
    assert "benchmarks.harness" in graph[("benchmarks", "handlegrasp")]
    assert graph[("handlegrasp", "envs")] == {"handlegrasp.cli": True}
