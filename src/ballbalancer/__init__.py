"""Rigid eccentric rotors with skew-mounted automatic ball balancers.

The public names (listed once, in ``__init__.pyi``) are loaded on first use, so that
``import ballbalancer`` — and the command line — pay only for what they touch: sympy,
numba and SciPy's integrators are not imported to read a case file.
"""

import lazy_loader as _lazy

__version__ = "0.1.0"

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
