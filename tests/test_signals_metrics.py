"""Dominant component, R^2 and NRMSE."""

from __future__ import annotations

import math

import numpy as np
import pytest

from magclamp import InputError, dominant_component, nrmse, r_squared


def test_dominant_component_of_a_noisy_two_tone_signal():
    rng = np.random.default_rng(3)
    t = np.arange(20000) / 2000.0
    x = 4e-3 * np.sin(2 * np.pi * 1.7 * t + 0.4) + 1e-3 * np.sin(2 * np.pi * 9 * t) + 0.002
    x = x + rng.normal(0, 1e-4, t.size)
    d = dominant_component(t, x)
    # noise 1e-4 over 20000 samples: amplitude std ~ 1e-4 sqrt(2/20000) = 1e-6
    assert d.amplitude == pytest.approx(4e-3, abs=5e-6)
    assert d.frequency == pytest.approx(1.7, rel=1e-4)
    assert d.offset == pytest.approx(0.002, abs=1e-5)


def test_dominant_component_nonuniform_and_constant():
    t = np.sort(np.random.default_rng(0).uniform(0, 5, 3000))
    d = dominant_component(t, 2e-3 * np.cos(2 * np.pi * 2.0 * t))
    assert d.frequency == pytest.approx(2.0, rel=1e-3)
    assert dominant_component(t, np.full(t.size, 1.0)).amplitude == 0.0


def test_r_squared_and_nrmse_definitions():
    m = np.array([1.0, 2.0, 3.0, 4.0])
    s = np.array([1.1, 1.9, 3.2, 3.8])
    # worked by hand: residuals -0.1, 0.1, -0.2, 0.2 give SS_res = 0.1 and a mean square
    # error of 0.025; about the mean 2.5, SS_tot = 5, the variance 1.25, the mean square 7.5
    assert r_squared(m, s) == pytest.approx(1 - 0.1 / 5, rel=1e-14)
    assert nrmse(m, s) == pytest.approx(math.sqrt(0.025) / 3.0, rel=1e-14)  # range 4 - 1
    assert nrmse(m, s, normalization="std") == pytest.approx(math.sqrt(0.025 / 1.25), rel=1e-14)
    assert nrmse(m, s, normalization="rms") == pytest.approx(math.sqrt(0.025 / 7.5), rel=1e-14)


def test_metric_errors():
    with pytest.raises(InputError, match="same length"):
        r_squared([1.0, 2.0], [1.0, 2.0, 3.0])
    with pytest.raises(InputError, match="constant"):
        r_squared([1.0, 1.0], [1.0, 2.0])
    with pytest.raises(InputError, match="normalization"):
        nrmse([1.0, 2.0], [1.0, 2.0], normalization="x")  # type: ignore[arg-type]
