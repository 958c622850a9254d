"""The adaptive loss as a ``torch.autograd.Function``, tau detached (needs torch).

The recipe: the forward pass solves tau per pair and returns the mean loss of eq. 6; the
backward pass returns ``-sigmoid(-d_i / tau_i) / N`` times the incoming gradient, tau held
fixed, as the paper trains (Algorithm 1). The numbers come from ``adapref.loss`` in float64 on
the CPU; the gradient is returned on ``d``'s device and dtype::

    import torch
    from adapref.loss import AdaptiveLoss
    from adapref.torch_loss import adaptive_loss

    loss = AdaptiveLoss()                      # the paper's robotic-control settings
    d = reward_model(z_w) - reward_model(z_l)  # shape (N,)
    adaptive_loss(d, loss).backward()

This is the same as writing the loss in torch with ``tau = torch.as_tensor(loss.tau(d)).detach()``
and ``(-tau * F.logsigmoid(d / tau) + (rho0 - ln 2) * tau).mean()`` (the tests check it), without
the solver in torch.
"""

import torch

__all__ = ["AdaptiveLossFunction", "adaptive_loss"]


class AdaptiveLossFunction(torch.autograd.Function):
    """``apply(d, loss)``: the mean adaptive loss over the 1-D tensor ``d``."""

    @staticmethod
    def forward(ctx, d, loss):
        mean, grad, _tau = loss.batch_loss(d.detach().to("cpu", torch.float64).numpy())
        ctx.save_for_backward(torch.from_numpy(grad).to(d.device, d.dtype))
        return d.new_tensor(mean)

    @staticmethod
    def backward(ctx, g):
        (grad,) = ctx.saved_tensors
        return g * grad, None


def adaptive_loss(d, loss):
    """The mean adaptive loss of eq. 6 over ``d`` (1-D tensor) with ``loss``'s settings."""
    return AdaptiveLossFunction.apply(d, loss)
