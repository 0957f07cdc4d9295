"""Compiled numerics: machine-code kernels generated from the symbolic model, and numba
drivers compiled once for every model.

:func:`compile_model` gives the :class:`CompiledModel` of a number of balls and a damping
frame; its methods are the one way into compiled code.
"""

from .._status import BranchEnd as BranchEnd
from .._status import IntegratorStatus as IntegratorStatus
from .._status import NewtonStatus as NewtonStatus
from ._arclength import ArclengthProblem as ArclengthProblem
from ._arclength import TraceControls as TraceControls
from ._arclength import TracedPoints as TracedPoints
from ._equilibrium import Descriptions as Descriptions
from ._equilibrium import NewtonResults as NewtonResults
from ._equilibrium import NewtonSettings as NewtonSettings
from ._integration import ContactSet as ContactSet
from ._integration import Integration as Integration
from ._integration import MotorDrive as MotorDrive
from ._integration import Run as Run
from ._integration import SettleControl as SettleControl
from ._integration import SpeedTable as SpeedTable
from ._integration import StepControl as StepControl
from ._kernels import KERNEL_VERSION as KERNEL_VERSION
from ._kernels import KERNELS as KERNELS
from ._kernels import PARTS as PARTS
from ._kernels import KernelTable as KernelTable
from ._model import TASKS as TASKS
from ._model import CompiledModel as CompiledModel
from ._model import Trace as Trace
from ._model import compile_model as compile_model
from ._model import compile_task as compile_task
from ._model import first_use_notice as first_use_notice
from ._watch import CHECK_EVERY as CHECK_EVERY
from ._watch import watching as watching
