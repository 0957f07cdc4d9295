"""Compiled numerics: numba kernels generated from the symbolic model (private modules)."""

from ._model import CompiledModel as CompiledModel
from ._model import compile_model as compile_model
from ._model import kernel_cache_dir as kernel_cache_dir
