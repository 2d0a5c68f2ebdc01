"""capbench.load_plugin: the plugins tests/cli builds, loaded into the module and used by name as the
CLI uses them by file (--planner-plugin, --global-plugin), to the same record."""

import math
import os
import shutil

import pytest

import capbench


def plugin(name):
    # ctest sets CAPBENCH_TEST_PLUGIN_DIR (python/CMakeLists.txt); by hand, the release build's.
    folder = os.environ.get("CAPBENCH_TEST_PLUGIN_DIR") or os.path.join(
        capbench.SOURCE_DIR, "build", "release", "tests", "cli", "plugins")
    path = os.path.join(folder, "lib" + name + ".so")
    if not os.path.isfile(path):
        pytest.fail(f"the test plugin is not at {path} (build tests/cli's plugins, or set CAPBENCH_TEST_PLUGIN_DIR)")
    return path


def without_timing(summary):
    s = dict(summary)
    s.pop("timing")
    return s


def test_load_plugin_registers_each_kind_by_name(tmp_path):
    both = capbench.load_plugin(plugin("faulty_global"))
    assert [(p["kind"], p["name"]) for p in both] == [("planner", "faulty_twin"), ("global_source", "faulty_global")]
    assert both[0]["file"] == both[1]["file"] == os.path.realpath(plugin("faulty_global"))
    assert both[0]["hash"] == both[1]["hash"] and len(both[0]["hash"]) == 16
    assert both[0]["abi_version"] == capbench.PLUGIN_ABI == 2
    assert capbench.__version__.count(".") == 2
    # Loading a file again is the same plugins, not a clash with themselves.
    assert capbench.load_plugin(plugin("faulty_global")) == both
    assert [p["name"] for p in capbench.load_plugin(plugin("faulty"))] == ["faulty"]
    assert {"faulty", "faulty_twin"} <= set(capbench.local_planners())
    assert "faulty_global" in capbench.global_sources() and "faulty_global" not in capbench.local_planners()
    # Another file with a loaded plugin's name is refused, not a second 'faulty'.
    copy = tmp_path / "libcopy.so"
    shutil.copyfile(plugin("faulty"), copy)
    with pytest.raises(capbench.InputError, match="name 'faulty' is taken by the planner plugin"):
        capbench.load_plugin(str(copy))
    with pytest.raises(capbench.InputError, match="ABI 999"):
        capbench.load_plugin(plugin("bad_abi_global"))
    with pytest.raises(capbench.InputError, match="has neither capbench_planner_plugin_v1 nor"):
        capbench.load_plugin(plugin("no_symbol"))
    with pytest.raises(capbench.InputError, match="file not found"):
        capbench.load_plugin(os.path.join(os.path.dirname(plugin("faulty")), "libmissing.so"))


def test_plugins_in_an_episode_are_the_clis(smoke_hill, cli, tmp_path):
    capbench.load_plugin(plugin("faulty"))
    capbench.load_plugin(plugin("faulty_global"))
    settings = {"faulty.v": 0.4, "faulty_global.spacing_m": 0.5, "episode.timeout_s": 40}
    e = capbench.run_episode(smoke_hill, planner="faulty", global_source="faulty_global", settings=settings)
    c = cli("episode", smoke_hill.file, "--planner-plugin", plugin("faulty"), "--global-plugin",
            plugin("faulty_global"), "--set", "faulty.v=0.4", "--set", "faulty_global.spacing_m=0.5", "--set",
            "episode.timeout_s=40", "--out", tmp_path / "cli")
    assert e["status"] == c["status"] == "reached"
    # The same record, bit for bit (paths, hashes, settings), except the wall-clock block.
    assert without_timing(e["summary"]) == without_timing(c)
    s = e["summary"]
    assert s["global_path_plugin"]["name"] == "faulty_global"
    assert s["global_path_plugin"]["file"] == os.path.realpath(plugin("faulty_global"))
    assert s["local_planner_plugin"]["name"] == "faulty"
    assert s["global_plan"]["config"] == {"fault": "none", "spacing_m": 0.5}
    assert s["config"]["planner"]["v"] == 0.4

    # A fault of the source is the episode's status, here as in the CLI.
    nan = capbench.run_episode(smoke_hill, planner="faulty", global_source="faulty_global",
                               settings={"faulty_global.fault": "nan"})
    assert nan["status"] == "global_plan_failed" and nan["series"] is None
    assert "non-finite pose" in nan["summary"]["detail"]
    with pytest.raises(capbench.InputError, match="faulty_global.spacing_m"):
        capbench.run_episode(smoke_hill, planner="faulty", global_source="faulty_global",
                             settings={"faulty_global.spacing_m": -1})


def test_plugins_in_a_plan(smoke_hill):
    capbench.load_plugin(plugin("faulty_global"))
    task = smoke_hill.tasks[0]
    p = capbench.plan(smoke_hill, task["start"], task["goal"], planner="faulty_twin", global_source="faulty_global",
                      settings={"faulty_global.spacing_m": 0.5, "v": 0.2}, map="whole")
    assert p["status"] == "ok" and p["global"] == "faulty_global"
    g = p["global_path"]
    # The straight line at 0.5 m from the start to the goal.
    assert (g["x"][0], g["y"][0]) == pytest.approx(tuple(task["start"][:2]))
    assert (g["x"][-1], g["y"][-1]) == pytest.approx(tuple(task["goal"][:2]))
    steps = [math.hypot(g["x"][k + 1] - g["x"][k], g["y"][k + 1] - g["y"][k]) for k in range(len(g["x"]) - 1)]
    assert max(steps) <= 0.5 + 1e-9
    # faulty_twin's 20 steps of 0.1 s at v = 0.2 m/s.
    assert p["trajectory"]["x"].size == 21
