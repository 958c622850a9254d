"""The preference losses on NumPy arrays (paper Sections 3.2-3.6).

For a reward difference ``d = r(z_w) - r(z_l)``:

- Bradley-Terry (eq. 1-2): ``-log sigmoid(d)``, gradient ``-sigmoid(-d)``.
- The adaptive loss (eq. 4, linear regulariser; eq. 12, quadratic)::

      l(d) = min_{tau0 <= tau <= tau_max}  -tau log sigmoid(d / tau) + (rho0 - ln 2) tau
      l(d) = min_{tau >= tau0}             -tau log sigmoid(d / tau) + rho0 tau^2 - (ln 2) tau

  with tau solved per pair, exactly (``solver="exact"``: ``clip(|d| / c(rho0), tau0, tau_max)``
  for the linear form) or by the paper's projected Newton (eq. 8-9; ``solver="newton"``,
  ``newton_iters`` steps from ``tau_init``). The model sees ``-sigmoid(-d / tau)``: tau is held
  fixed in the backward pass.

Inputs are float64 or float32 arrays of any shape (other dtypes are converted to float64); the
computation is in float64 and the outputs have the input's dtype and shape. A C-contiguous
float64 array is read in place; other layouts are copied once. Non-finite inputs and settings
outside their ranges raise ``ValueError`` naming the value and what was expected.

    >>> from adapref.loss import AdaptiveLoss
    >>> loss = AdaptiveLoss(solver="exact")
    >>> tau, value, grad = loss.eval([-2.0, 0.0, 2.0])
"""

import numpy as np

from . import _native

__all__ = ["AdaptiveLoss", "bradley_terry", "bradley_terry_grad", "default_config"]


def _floats(x, name="d"):
    a = np.asarray(x)
    if a.dtype not in (np.float64, np.float32):
        try:
            a = a.astype(np.float64)
        except (TypeError, ValueError) as e:
            raise ValueError(f"{name}: expected numbers, got an array of {a.dtype} ({e})") from None
    return np.ascontiguousarray(a)


def bradley_terry(d):
    """``-log sigmoid(d)`` per entry (eq. 1-2)."""
    return _native.bradley_terry(_floats(d))


def bradley_terry_grad(d):
    """``d/dd -log sigmoid(d) = -sigmoid(-d)`` per entry."""
    return _native.bradley_terry_grad(_floats(d))


def default_config():
    """The library's default settings (the paper's robotic-control loss: linear, tau0 0.1,
    tau_max 5, rho0 0.1, projected Newton with 3 steps from tau = 1), as keyword arguments of
    ``AdaptiveLoss``."""
    return dict(_native.default_config())


class AdaptiveLoss:
    """The adaptive loss with checked settings.

    Keyword arguments (each defaults to ``default_config()``'s value): ``regularizer``
    (``"linear"`` or ``"quadratic"``), ``tau0``, ``tau_max`` (linear only), ``rho0`` (in
    (0, ln 2) for linear, > 0 for quadratic), ``solver`` (``"newton"`` or ``"exact"``),
    ``newton_iters`` and ``tau_init`` (Newton only). ``AdaptiveLoss(**loss.config)`` rebuilds
    the same loss.
    """

    def __init__(self, **settings):
        self._loss = _native.AdaptiveLoss(**settings)

    @property
    def config(self):
        """The settings as a dict."""
        return dict(self._loss.config)

    @property
    def domain(self):
        """``(tau0, tau_max)``; ``tau_max`` is ``inf`` for the quadratic regulariser."""
        return self._loss.domain

    def tau(self, d):
        """The configured solver's tau for every entry of ``d``."""
        return self._loss.tau(_floats(d))

    def eval(self, d):
        """``(tau, loss, grad)`` per entry, tau solved and ``grad = dl/dd`` at the detached tau:
        the columns of ``adapref tau --format csv``."""
        return self._loss.eval(_floats(d))

    def value(self, d, tau):
        """``l(d, tau)`` per entry at the given tau (same shape as ``d``, inside the domain)."""
        return self._loss.value(_floats(d), _floats(tau, "tau"))

    def grad(self, d, tau):
        """``dl/dd = -sigmoid(-d / tau)`` per entry at the given tau."""
        return self._loss.grad(_floats(d), _floats(tau, "tau"))

    def batch_loss(self, d):
        """The mean loss of eq. 6 with tau solved and held fixed: ``(L, dL/dd, tau)``, where
        ``dL/dd_i = -sigmoid(-d_i / tau_i) / N``."""
        return self._loss.batch_loss(_floats(d))

    def __repr__(self):
        return repr(self._loss)
