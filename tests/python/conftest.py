"""Shared fixtures: seeded random states of RoboBee magnitude, the paper's controller."""

from __future__ import annotations

import numpy as np
import pytest

import vcpflight as vf


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    return vf.quat_to_rot(q / np.linalg.norm(q))


def random_state(rng: np.random.Generator) -> vf.State:
    return vf.State(
        r=rng.uniform(-1, 1, 3),
        R=random_rotation(rng),
        v=rng.uniform(-2, 2, 3),
        omega=rng.uniform(-20, 20, 3),
    )


def random_input(rng: np.random.Generator) -> np.ndarray:
    return np.concatenate([[rng.uniform(0, 30)], rng.uniform(-2e-7, 2e-7, 3)])


def random_reference(rng: np.random.Generator) -> vf.Reference:
    return vf.Reference(
        phi=rng.uniform(-0.5, 0.5, 3), phi_dot=rng.uniform(-1, 1, 3), phi_ddot=rng.uniform(-30, 30, 3)
    )


def eq32_error(c: vf.VcpController, plant: vf.VehicleParams, x: vf.State, r: vf.Reference, b_hat: float):
    """Eq. (32) under tracking (33) with the estimate b_hat: V_dot along the plant (drag b)
    minus V_dot along the plant with b := b_hat, against (b - b_hat) f4. Returns the error
    relative to the size of the terms, and the controller output."""
    out = c.tracking(x, b_hat, r)
    v_true = vf.analysis.lyapunov_V_dot(c, x, vf.plant_derivative(plant, x, out.u), r)
    v_bhat = vf.analysis.lyapunov_V_dot(c, x, vf.plant_derivative(plant.replace(b_w=b_hat), x, out.u), r)
    lhs, rhs = v_true - v_bhat, (plant.b_w - b_hat) * out.f4
    return abs(lhs - rhs) / (abs(v_true) + abs(v_bhat) + abs(rhs)), out


def rel_err(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.linalg.norm(a - b) / max(np.linalg.norm(a), np.linalg.norm(b), 1e-300))


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)


@pytest.fixture(scope="session")
def paper_controller() -> vf.VcpController:
    return vf.VcpController(vf.VehicleParams(), vf.Gains.paper(3.0))
