import torch

from torchsph.eos import Linear, Tait


def test_tait_values_and_inverse():
    eos = Tait(rho0=1000.0, c0=20.0)
    rho = torch.linspace(990.0, 1030.0, 9, dtype=torch.float64)
    p = eos.pressure(rho)
    assert eos.pressure(torch.tensor(1000.0, dtype=torch.float64)) == 0.0
    # c^2 = dp/drho = c0^2 at the reference density
    r = torch.tensor(1000.0, dtype=torch.float64, requires_grad=True)
    (dp,) = torch.autograd.grad(eos.pressure(r), r)
    assert abs(dp.item() - 400.0) < 1e-9
    torch.testing.assert_close(eos.density(p), rho, rtol=1e-13, atol=0)
    assert abs(eos.pressure(torch.tensor(1010.0, dtype=torch.float64)).item()
               - 1000.0 * 400.0 / 7.0 * (1.01 ** 7 - 1.0)) < 1e-8


def test_linear_inverse():
    eos = Linear(rho0=1000.0, c0=20.0, background=5.0)
    rho = torch.linspace(990.0, 1030.0, 9, dtype=torch.float64)
    torch.testing.assert_close(eos.density(eos.pressure(rho)), rho, rtol=1e-14, atol=0)
