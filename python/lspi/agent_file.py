"""The policy file that C++ and Python share (``lspi::save`` / ``lspi::load``, docs/file_format.md).

:meth:`lspi.Aolspi.save` (and the other agents') writes it through the C++ core, adding three
text records of its own: ``python.class``, ``python.config`` (the constructor arguments, JSON) and
``python.history`` (the learning records, JSON). :func:`lspi.load` reads it back, or a file written
by a C++ program (which has no ``python.*`` records: the configuration is then read from the
agent, with the exploration schedule (33) at its defaults), or an ``.npz`` file of earlier
versions of this package.
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Union

from . import _core
from .history import history_state, restored_history

__all__ = ["save_agent", "load_agent", "MAGIC"]

#: The first eight bytes of a policy file.
MAGIC = b"LSPIFILE"
PathLike = Union[str, "os.PathLike[str]"]


def save_agent(agent: Any, path: PathLike) -> None:
    """Write ``agent`` (an lspi agent) to ``path`` in the shared format (atomically)."""
    target = os.fspath(path)
    if os.path.isdir(target):
        raise ValueError(f"path: {target!r} is a directory; give a file name such as agent.lspi")
    extra = {"python.class": type(agent).__name__, "python.config": json.dumps(agent._config),
             "python.history": json.dumps(list(agent.history)),
             "python.history_state": json.dumps(history_state(agent.history))}
    with agent._exclusive("save") as core:
        _core.save_agent(core, target, extra)


def _config_of(core: Any) -> Dict[str, Any]:
    """Constructor arguments of the Python class for a C++ agent (a file written by C++)."""
    p = core.parameters
    config: Dict[str, Any] = {"gamma": p.gamma, "beta": p.beta, "k_theta": p.k_theta, "seed": p.seed,
                              "solver": p.solver, "sigma": [float(x) for x in core.sigma]}
    if p.zero_start:
        config["A_start"] = "zero"
    space = core.actions
    if space.is_discrete:
        config["actions"] = [float(a) for a in space.values]
    elif core.name == "oklspi":  # continuous-action OKLSPI: the interval alone (no action basis)
        config["action_range"] = [float(space.low), float(space.high)]
    else:
        config.update(action_range=[float(space.low), float(space.high)], M=int(space.M))
    if core.name == "olspi":
        config["centers"] = [[float(x) for x in row] for row in core.centers]
    else:
        d = core.dictionary_parameters
        config.update(mu0=d.threshold, sparsification=d.rule, p_e=d.trust_radius)
        if d.kernel != "gaussian":  # as the Python agents write it: only for a compact kernel
            config.update(kernel=d.kernel, kernel_radius=d.kernel_radius)
        if core.system_kind == "sparse":  # likewise only for the sparse system
            config["system"] = "sparse"
            t = core.theta_options
            if t.solver != "exact":  # and for a theta option beside the paper's exact solve
                config.update(theta_solver=t.solver, theta_tolerance=t.tolerance,
                              theta_max_iterations=t.max_iterations, ilstd_updates=t.updates)
    return config


def _check_config(config: Dict[str, Any], derived: Dict[str, Any]) -> None:
    """``python.config`` must say what the agent's own records say, before anything is built from
    it (a crafted config must not make the constructor allocate a basis the file does not hold)."""
    optional = {"epsilon", "epsilon_min", "action_range", "M", "actions", "A_start"}
    unexpected = sorted(set(config) - set(derived) - optional)
    if unexpected:
        raise ValueError(f"python.config: unexpected {', '.join(unexpected)}")
    missing = sorted((set(derived) - {"A_start"} | {"epsilon", "epsilon_min"}) - set(config))
    if missing:
        raise ValueError(f"python.config: missing {', '.join(missing)}")
    for key, value in derived.items():
        if key != "A_start" and config[key] != value:
            raise ValueError(f"python.config does not describe the agent stored in the file ({key} differs)")


def load_agent(path: PathLike) -> Any:
    """Read an agent file of the shared format; ValueError naming the reason otherwise."""
    from .agents import _CLASSES

    name = os.fspath(path)
    core, texts = _core.load_agent(name)  # the C++ reader checks the layout, the CRC and the agent
    if texts.get("python.class") in ("Lspi", "Klspi"):  # a batch policy (lspi.batch)
        from .batch import load_batch
        try:
            return load_batch(core, texts, name)
        except Exception as error:
            raise ValueError(f"path: {name!r} is not a valid lspi agent file ({type(error).__name__}: {error})") from None
    by_kind = {"olspi": "Olspi", "oklspi": "Oklspi", "aolspi": "Aolspi"}
    try:
        class_name = texts.get("python.class", by_kind[core.name])
        if class_name not in _CLASSES or class_name != by_kind[core.name]:
            raise ValueError(f"python.class {class_name!r} does not match the {core.name} agent of the file")
        # A file of C++ alone has no exploration schedule (33): the constructor's defaults.
        config = (json.loads(texts["python.config"]) if "python.config" in texts
                  else {**_config_of(core), "epsilon": 0.95, "epsilon_min": 0.05})
        history = json.loads(texts.get("python.history", "[]"))
        if not isinstance(config, dict):
            raise ValueError("python.config: expected a mapping of constructor arguments")
        if not isinstance(history, list) or not all(isinstance(h, dict) for h in history):
            raise ValueError("python.history: expected a list of records")
        _check_config(config, _config_of(core))
        agent = _CLASSES[class_name](**config)  # validates the configuration as a constructor call
        if not _core.same_configuration(agent._core_agent, core):
            raise ValueError("python.config does not describe the agent stored in the file")
    except Exception as error:
        raise ValueError(f"path: {name!r} is not a valid lspi agent file ({type(error).__name__}: {error})") from None
    agent._agent = core
    try:
        agent.history = restored_history(history, json.loads(texts["python.history_state"])
                                         if "python.history_state" in texts else None)
    except Exception as error:
        raise ValueError(f"path: {name!r} is not a valid lspi agent file ({type(error).__name__}: {error})") from None
    return agent


def is_agent_file(path: PathLike) -> bool:
    """Whether ``path`` starts with the shared format's magic bytes. A path that is not a regular
    file (missing, a directory, a FIFO that would block) is a ValueError naming it."""
    import stat

    name = os.fspath(path)
    try:  # opened without blocking and checked on the descriptor: a FIFO cannot hold it up
        fd = os.open(name, os.O_RDONLY | os.O_NONBLOCK)
    except OSError as error:
        raise ValueError(f"path: {name!r} cannot be read ({error.strerror})") from None
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise ValueError(f"path: {name!r} is not a regular file")
    with os.fdopen(fd, "rb") as handle:
        return handle.read(len(MAGIC)) == MAGIC
