"""The losses on NumPy arrays: the same tau, loss and gradient as `adapref tau --format csv`,
float32 in and out, clear errors, and the torch recipe (where torch is installed)."""

import math

import numpy as np
import pytest

from adapref.loss import AdaptiveLoss, bradley_terry, bradley_terry_grad, default_config

D = np.array([-300.0, -12.5, -2.0, -0.3, -1e-9, 0.0, 1e-12, 0.05, 0.5, 1.0, 2.0, 7.25, 40.0, 1e6])

SETTINGS = [
    dict(regularizer="linear", solver="exact"),
    dict(regularizer="linear", solver="newton", newton_iters=3, tau_init=1.0),
    dict(regularizer="linear", solver="newton", newton_iters=5, tau_init=0.7, rho0=0.3, tau0=0.05, tau_max=2.0),
    dict(regularizer="quadratic", solver="exact", rho0=0.05),
    dict(regularizer="quadratic", solver="newton", newton_iters=4, tau_init=1.0, rho0=0.2),
]


def cli_args(s):
    args = ["tau", "--format", "csv", "--regularizer", s["regularizer"], "--solver", s["solver"]]
    for key, flag in [("newton_iters", "--newton-iters"), ("tau_init", "--tau-init"), ("rho0", "--rho0"),
                      ("tau0", "--tau0"), ("tau_max", "--tau-max")]:
        if key in s:
            args += [flag, repr(s[key])]
    return args


@pytest.mark.parametrize("settings", SETTINGS, ids=lambda s: f"{s['regularizer']}-{s['solver']}")
def test_tau_loss_and_grad_equal_the_cli_exactly(settings, cli):
    loss = AdaptiveLoss(**settings)
    # The CLI's default settings are its own flags' (exact solver); pass every setting.
    full = {**default_config(), **settings}
    if full["solver"] == "exact":
        full.pop("newton_iters", None), full.pop("tau_init", None)
    text = cli(*cli_args(full), stdin="\n".join(repr(float(x)) for x in D) + "\n")
    rows = [list(map(float, line.split(","))) for line in text.strip().splitlines()[1:]]
    cli_d, cli_tau, cli_loss, cli_grad = map(np.array, zip(*rows))
    tau, value, grad = loss.eval(D)
    assert np.array_equal(cli_d, D)
    assert np.array_equal(tau, cli_tau)
    assert np.array_equal(value, cli_loss)
    assert np.array_equal(grad, cli_grad)
    # The batch solver is the per-pair one, bit for bit; value and grad at that tau too.
    assert np.array_equal(loss.tau(D), tau)
    assert np.array_equal(loss.value(D, tau), value)
    assert np.array_equal(loss.grad(D, tau), grad)


def test_batch_loss_is_the_mean_with_tau_detached():
    loss = AdaptiveLoss()
    mean, grad, tau = loss.batch_loss(D)
    _, value, g = loss.eval(D)
    assert math.isclose(mean, value.mean(), rel_tol=1e-15)
    assert np.array_equal(grad, g / len(D))
    assert np.array_equal(tau, loss.tau(D))


def test_exact_tau_is_the_closed_form():
    loss = AdaptiveLoss(solver="exact")
    tau = loss.tau(D)
    # tau* = clip(|d| / c, tau0, tau_max); c(0.1) from tau*(2) = 2 / c (the library's doc test).
    c = 2.0 / 2.119895
    assert np.allclose(tau, np.clip(np.abs(D) / c, 0.1, 5.0), rtol=1e-6)


def test_bradley_terry_is_softplus_of_minus_d():
    assert np.allclose(bradley_terry(D), np.logaddexp(0.0, -D), rtol=1e-15, atol=0)
    assert np.allclose(bradley_terry_grad(D), -np.exp(-np.logaddexp(0.0, D)), rtol=1e-12, atol=0)  # -1 / (1 + e^d)


def test_float32_in_float32_out_any_shape():
    loss = AdaptiveLoss()
    d32 = D[:12].reshape(3, 4).astype(np.float32)
    tau, value, grad = loss.eval(d32)
    assert tau.dtype == value.dtype == grad.dtype == np.float32 and tau.shape == (3, 4)
    ref = loss.eval(d32.astype(np.float64).ravel())
    for got, want in zip((tau, value, grad), ref):
        assert np.array_equal(got.ravel(), want.astype(np.float32))
    assert bradley_terry(d32).dtype == np.float32
    # Integers and lists become float64; a strided view gives the contiguous copy's values.
    assert loss.tau([1, 2]).dtype == np.float64
    assert np.array_equal(loss.tau(D[::2]), loss.tau(D.copy()[::2].copy()))


@pytest.mark.parametrize(
    "settings, message",
    [
        (dict(rho0=0.8), r"rho0 = 0.8 is outside \(0, ln 2\)"),
        (dict(rho0=float("nan")), "rho0 = NaN is not finite"),
        (dict(tau0=0.0), "tau0 = 0 must be > 0"),
        (dict(tau_max=0.05), "tau_max = 0.05 must be > tau0 = 0.1"),
        (dict(regularizer="quadratic", rho0=-1.0), "rho0 = -1 must be > 0 for the quadratic"),
        (dict(solver="newton", tau_init=-1.0), "tau_init = -1 must be > 0"),
        (dict(regularizer="cubic"), 'regularizer = "cubic"; expected "linear" or "quadratic"'),
        (dict(solver="bisection"), 'solver = "bisection"; expected "newton" or "exact"'),
        (dict(solver="exact", newton_iters=3), 'solver = "exact" takes neither'),
    ],
)
def test_settings_outside_their_ranges_raise_value_errors(settings, message):
    with pytest.raises(ValueError, match=message):
        AdaptiveLoss(**settings)


def test_config_round_trips():
    for s in SETTINGS:
        loss = AdaptiveLoss(**s)
        assert AdaptiveLoss(**loss.config).config == loss.config
        assert {k: loss.config[k] for k in s} == s
    assert AdaptiveLoss().config == default_config()
    assert AdaptiveLoss(regularizer="quadratic").domain == (0.1, math.inf)


def test_bad_arrays_raise_value_errors():
    loss = AdaptiveLoss()
    with pytest.raises(ValueError, match=r"d\[2\] \(flat index\) = NaN is not finite"):
        loss.eval([0.0, 1.0, np.nan])
    with pytest.raises(ValueError, match=r"d\[0\] \(flat index\) = inf"):
        bradley_terry(np.array([np.inf], dtype=np.float32))
    with pytest.raises(ValueError, match=r"d has shape \[3\] but tau has shape \[2\]"):
        loss.value(np.zeros(3), np.ones(2))
    with pytest.raises(ValueError, match=r"tau\[1\] \(flat index\) = 9 is outside the domain \[0.1, 5\]"):
        loss.grad(np.zeros(2), np.array([1.0, 9.0]))
    with pytest.raises(ValueError, match="expected numbers"):
        loss.tau(["a", "b"])


def test_torch_recipe_matches_the_loss_written_in_torch():
    torch = pytest.importorskip("torch")
    import torch.nn.functional as F

    from adapref.torch_loss import adaptive_loss

    loss = AdaptiveLoss(rho0=0.2)
    d = torch.tensor(D[1:-1], dtype=torch.float64, requires_grad=True)
    ours = adaptive_loss(d, loss)
    ours.backward()
    tau = torch.as_tensor(loss.tau(d.detach().numpy()))
    d2 = d.detach().clone().requires_grad_(True)
    ref = (-tau * F.logsigmoid(d2 / tau) + (0.2 - math.log(2)) * tau).mean()
    ref.backward()
    assert torch.allclose(ours, ref, rtol=1e-12, atol=0)
    assert torch.allclose(d.grad, d2.grad, rtol=1e-12, atol=1e-15)
