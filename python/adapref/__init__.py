"""adapref from Python.

- ``adapref.envs``: HalfCheetah, Ant and Hopper as PyBullet 3.2.7 defines them (on rapier3d,
  measured against PyBullet's recorded runs), as gymnasium environments registered as
  ``adapref/HalfCheetah-v0``, ``adapref/Ant-v0`` and ``adapref/Hopper-v0``, and a vector env
  that steps N robots inside Rust.
- ``adapref.loss``: the Bradley-Terry and adaptive losses (Ada-Pref, eq. 4 and 12 of the paper),
  their gradients and the per-pair tau (exact, or the paper's projected Newton) on NumPy arrays.
- ``adapref.torch_loss``: the adaptive loss as a ``torch.autograd.Function`` with tau detached
  (needs torch).

The same library runs the command line (``adapref tau``, ``adapref env``), with the same numbers.
"""

from ._native import __version__
from . import envs, loss

__all__ = ["__version__", "envs", "loss"]
