"""lspi: online least-squares policy iteration for control, with automatic kernel features.

The agents of the paper "Least-squares policy iteration algorithms for robotics: Online,
continuous, and automatic":

- :class:`Olspi`  -- online LSPI on a fixed RBF grid, discrete or Chebyshev continuous actions;
- :class:`Oklspi` -- online kernel LSPI (Table 2), kernel over (s, a), discrete actions;
- :class:`Aolspi` -- automated online LSPI (Table 3), state-kernel dictionary x Chebyshev actions.

With vector-valued actions (d_a = 1..3, :mod:`lspi.vector_agents`): :class:`VectorOlspi`,
:class:`VectorAolspi`, and the paper's baseline of one scalar agent per action variable,
:class:`ParallelInstances`.

The numerics live in a C++17/Eigen core (:mod:`lspi._core`); this package is its Python face.
:mod:`lspi.tasks` holds the paper's tasks on its plant FMUs (:mod:`lspi.plants`), :mod:`lspi.envs`
their gymnasium environments.
"""

from . import _core, problem, tasks, widths
from .health import HealthMonitor, Validation
from .history import TrialHistory
from .running import RunningPlantLearner
from .residual import ResidualEnvironment
from .population import WidthPopulation
from .agents import Aolspi, Oklspi, Olspi, load
from .batch import Klspi, Lspi
from .batch_selection import select_learner
from .dataset import TransitionDataset
from .environments import Environment, FunctionEnvironment, GymEnvironment, as_environment
from .vector_agents import ParallelInstances, VectorAolspi, VectorOlspi
from .vector_environments import VectorEnvironment, VectorGymEnvironment

__version__: str = _core.__version__

__all__ = [
    "Olspi",
    "Oklspi",
    "Aolspi",
    "VectorOlspi",
    "VectorAolspi",
    "ParallelInstances",
    "VectorEnvironment",
    "VectorGymEnvironment",
    "Lspi",
    "Klspi",
    "select_learner",
    "TransitionDataset",
    "load",
    "WidthPopulation",
    "Environment",
    "GymEnvironment",
    "FunctionEnvironment",
    "as_environment",
    "RunningPlantLearner",
    "ResidualEnvironment",
    "HealthMonitor",
    "Validation",
    "TrialHistory",
    "tasks",
    "widths",
    "problem",
    "__version__",
]
