"""capbench from Python: worlds, plans, episodes and a Gymnasium-shaped environment.

The C++ extension ``_capbench`` wraps the library the ``capbench`` CLI runs
(``World``, ``plan``, ``run_episode``, ``load_plugin`` for planners and global path
sources of one's own); this file adds ``Env``, the simulated
Scout driven one control period at a time by an action (v, omega).
"""

import math
import os

import numpy as np

from ._capbench import (  # noqa: F401  (the package's API)
    PLUGIN_ABI,
    SOURCE_DIR,
    __version__,
    EnvCore,
    InputError,
    World,
    global_sources,
    load_plugin,
    load_world,
    local_planners,
    plan,
    run_episode,
)

__all__ = ["PLUGIN_ABI", "SOURCE_DIR", "Env", "InputError", "World", "global_sources", "load_plugin", "load_world",
           "local_planners", "plan", "run_episode", "world_path"]

#: Statuses that end an episode as a failure (the simulator's events, as run_episode's).
FAILURES = ("tipped_over", "collision", "terrain_collision", "high_centred", "stuck", "out_of_map",
            "numerical_failure")


def world_path(name):
    """The file of a built-in world: 'hilliness', 'forest' (worlds/) or 'smoke_hill' (experiments/worlds/)."""
    for folder in ("worlds", os.path.join("experiments", "worlds")):
        path = os.path.join(SOURCE_DIR, folder, name + ".yaml")
        if os.path.isfile(path):
            return path
    raise InputError(f"<python>: world: '{name}' is not a built-in world")


try:  # Gymnasium's spaces and base class where it is installed; capbench does not need it.
    import gymnasium as _gym
except ImportError:
    _gym = None


class Box:
    """A box of float64 values (gymnasium.spaces.Box's low, high, shape, sample, contains, seed)."""

    def __init__(self, low, high, shape):
        self.shape = tuple(shape)
        self.dtype = np.float64
        self.low = np.broadcast_to(np.asarray(low, dtype=np.float64), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=np.float64), self.shape).copy()
        self._rng = np.random.default_rng()

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        return self._rng.uniform(self.low, self.high)

    def contains(self, x):
        x = np.asarray(x, dtype=np.float64)
        return x.shape == self.shape and bool(np.all((x >= self.low) & (x <= self.high)))

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape})"


class DictSpace(dict):
    """A dict of spaces (gymnasium.spaces.Dict's sample and seed)."""

    def seed(self, seed=None):
        for k, space in enumerate(self.values()):
            space.seed(None if seed is None else seed + k)

    def sample(self):
        return {key: space.sample() for key, space in self.items()}


def _box(low, high, shape):
    if _gym is not None:
        return _gym.spaces.Box(low=low, high=high, shape=shape, dtype=np.float64)
    return Box(low, high, shape)


def _dict_space(spaces):
    return _gym.spaces.Dict(spaces) if _gym is not None else DictSpace(spaces)


class Env(_gym.Env if _gym is not None else object):
    """The simulated Scout on a world's task, driven by (v, omega) one control period per step.

    Env(world, task=0, settings=None, time_limit_s=None, goal_reward=10.0, failure_penalty=-10.0)

    world: a World or a world file. task: a task index or name. settings: {KEY: VALUE} of
    episode.*, sim.*, mpc.* and ground.* (as ``capbench episode --set``); episode.control_hz
    sets the step's period, sim.map_size_m / sim.map_resolution_m the elevation map,
    sim.imu_noise_rad / sim.map_noise_m the sensor noise. time_limit_s: truncation
    (default episode.timeout_s, 120 s).

    Observation: {'elevation': (n, n) heights [m] of the local map centred on the robot,
    elevation[j, i] at info['map_origin'] + (i, j) * info['map_resolution'], NaN off the
    world; 'state': [x, y, z, roll, pitch, yaw, v, omega] as the robot senses it}.
    Action: (v [m/s], omega [rad/s]), clipped by the simulator to the robot's limits.
    Reward: progress towards the goal [m] in the step, plus goal_reward when the goal is
    reached and failure_penalty on a failure. terminated: the goal reached (within
    episode.goal_tolerance) or an event of the simulator (info['status'] in FAILURES);
    truncated: the time limit.
    """

    metadata = {"render_modes": []}

    def __init__(self, world, task=0, settings=None, time_limit_s=None, goal_reward=10.0, failure_penalty=-10.0):
        if not isinstance(world, World):
            world = load_world(os.fspath(world))
        self.world = world
        self._core = EnvCore(world, task, settings, time_limit_s)
        self.goal_reward = float(goal_reward)
        self.failure_penalty = float(failure_penalty)
        vmax, wmax = self._core.max_speed, self._core.max_yaw_rate
        self.action_space = _box(np.array([-vmax, -wmax]), np.array([vmax, wmax]), (2,))
        n = self._core.map_side
        self.observation_space = _dict_space({
            "elevation": _box(-np.inf, np.inf, (n, n)),
            "state": _box(-np.inf, np.inf, (8,)),
        })
        self.np_random = None
        self._distance = math.nan

    @property
    def goal(self):
        return self._core.goal

    @property
    def start(self):
        return self._core.start

    @property
    def control_period(self):
        """[s] of simulated time per step."""
        return self._core.control_period

    @property
    def time_limit_s(self):
        return self._core.time_limit_s

    @property
    def config(self):
        """The resolved episode, sim and mpc settings."""
        return self._core.config

    def reset(self, seed=None, options=None):
        """A fresh simulation at the task's start -> (obs, info).

        seed seeds the sensor noise (sim.seed) and the env's np_random; without it the
        next seed is drawn from np_random, as Gymnasium does.
        """
        if seed is not None:
            self.np_random = np.random.default_rng(seed)
            sim_seed = int(seed)
        else:
            if self.np_random is None:
                self.np_random = np.random.default_rng()
            sim_seed = int(self.np_random.integers(0, 2**63 - 1))
        elevation, state, info = self._core.reset(sim_seed)
        info["seed"] = sim_seed
        self._distance = info["distance_to_goal"]
        return {"elevation": elevation, "state": state}, info

    def step(self, action):
        """Holds (v, omega) for one control period -> (obs, reward, terminated, truncated, info)."""
        v, omega = (float(a) for a in np.asarray(action, dtype=np.float64).reshape(2))
        elevation, state, info = self._core.step(v, omega)
        status = info["status"]
        reward = self._distance - info["distance_to_goal"]
        self._distance = info["distance_to_goal"]
        terminated = status == "reached" or status in FAILURES
        truncated = status == "timeout"
        if status == "reached":
            reward += self.goal_reward
        elif status in FAILURES:
            reward += self.failure_penalty
        return {"elevation": elevation, "state": state}, float(reward), terminated, truncated, info

    def close(self):
        pass


if _gym is not None:
    try:
        _gym.register(id="capbench/Scout-v0", entry_point="capbench:Env")
    except Exception:  # already registered (a reload)
        pass
