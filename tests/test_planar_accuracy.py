"""The planar kernel at its default step against references that share no code with it.

The issue's clamp (disc pad R = 50 mm, I = 2e-3 kg m^2, K_theta = 20 N m/rad,
mu_s N = 13 N, mu_k N = 11.3 N, the paper's 0.67 kg, 14 967 N/m, 0.909 N s/m), 10 kHz,
no ``substeps`` given. Each reduction must stay within 2e-4 of its amplitude:

- translation along x: the exact event-driven 1-D kernel (``simulate(model="coulomb")``);
- rotation only: the same 1-D kernel with ``m -> I``, ``K -> K_theta``,
  ``F -> 2/3 mu N R`` (the disc's pure-spin torque);
- a circle with grounded damping: the steady sliding circle's equations solved here;
- a coupled Lissajous with rotation: an independent first-order Moreau stepper written
  below (bisection on the limit surface tabulated from scipy's elliptic integrals, and by
  Gauss quadrature where that closed form cancels), run at steps 80x and 160x finer and
  checked to have converged.
"""

from __future__ import annotations

import functools
import math

import numba
import numpy as np
from scipy import optimize, special

from magclamp import ClampParameters, simulate
from magclamp.planar import PlanarParameters, simulate_planar

M, KR, C, FK, FS = 0.67, 14967.0, 0.909, 11.3, 13.0
INERTIA, KT, R = 2e-3, 20.0, 0.05
TOL = 2e-4


def clamp(**kw):
    base = dict(
        mass=M,
        inertia=INERTIA,
        stiffness=KR,
        rotational_stiffness=KT,
        damping=C,
        rotational_damping=2e-3,
        friction_force=FK,
        static_friction_force=FS,
        contact_radius=R,
    )
    base.update(kw)
    return PlanarParameters(**base)


def _t(seconds, fs=1e4):
    return np.arange(round(seconds * fs) + 1) / fs


def test_translation_within_2e4_of_the_exact_1d_solution():
    t = _t(2.0)
    x = 2e-3 * np.sin(2 * np.pi * 2.0 * t)
    r = simulate_planar(clamp(), t, np.column_stack([x, 0 * t, 0 * t]))
    one = simulate(ClampParameters(M, KR, C, FK, static_friction_force=FS), t, x, model="coulomb")
    amp = 0.5 * (one.r2.max() - one.r2.min())
    assert r.converged and r.substeps == 1
    assert np.abs(r.pose[:, 0] - one.r2).max() < TOL * amp


def test_rotation_within_2e4_of_the_exact_1d_solution():
    t = _t(2.0)
    th = 0.08 * np.sin(2 * np.pi * 3.0 * t)
    p = clamp()
    r = simulate_planar(p, t, np.column_stack([0 * t, 0 * t, th]))
    mmax = 2.0 / 3.0 * R  # the disc's pure-spin torque per newton of mu N
    one = simulate(
        ClampParameters(INERTIA, KT, 2e-3, FK * mmax, static_friction_force=FS * mmax),
        t,
        th,
        model="coulomb",
    )
    amp = 0.5 * (one.r2.max() - one.r2.min())
    assert np.abs(r.pose[:, :2]).max() == 0.0
    assert np.abs(r.pose[:, 2] - one.r2).max() < TOL * amp


def test_circle_with_grounded_damping_within_2e4_of_its_closed_form():
    # master on a circle rho at rate Omega; the slave slides on a circle rho_s lagging by
    # phi: radially K (rho cos(phi) - rho_s) = -m Omega^2 rho_s, tangentially
    # K rho sin(phi) = mu_k N + c rho_s Omega (grounded damper against the slave's speed)
    rho, om, c = 5e-3, 2 * np.pi * 3.0, 3.0

    def rho_s(phi):
        return KR * rho * math.cos(phi) / (KR - M * om**2)

    phi = optimize.brentq(
        lambda f: KR * rho * math.sin(f) - FK - c * rho_s(f) * om, 0.0, 0.5 * math.pi
    )
    rs = rho_s(phi)
    t = _t(1.0)
    master = np.column_stack([rho * np.cos(om * t), rho * np.sin(om * t), 0 * t])
    q0 = [rs * math.cos(-phi), rs * math.sin(-phi), 0.0]
    u0 = [-rs * om * math.sin(-phi), rs * om * math.cos(-phi), 0.0]
    r = simulate_planar(
        clamp(damping=c, coupling="grounded"), t, master, initial_pose=q0, initial_velocity=u0
    )
    ang = om * t - phi
    exact = np.column_stack([rs * np.cos(ang), rs * np.sin(ang)])
    assert not r.stuck.any()
    assert np.abs(r.pose[:, :2] - exact).max() < TOL * rs


# -- an independent reference: first-order Moreau-Jean, the disc's surface tabulated --


def _disc_closed_form(eps):
    """(F/(mu N), M/(mu N R)) from scipy's complete elliptic integrals (planar notes)."""
    eps = np.asarray(eps, dtype=float)
    f = np.empty_like(eps)
    m = np.empty_like(eps)
    lo = eps < 1.0
    e = eps[lo]
    k, ee = special.ellipk(e**2), special.ellipe(e**2)
    with np.errstate(invalid="ignore", divide="ignore"):
        f[lo] = np.where(e > 0, 4 / (3 * np.pi) * ((1 + e**2) * ee - (1 - e**2) * k) / e, 0.0)
    m[lo] = 4 / (9 * np.pi) * ((4 - 2 * e**2) * ee - (1 - e**2) * k)
    e = eps[~lo]
    k, ee = special.ellipk(1 / e**2), special.ellipe(1 / e**2)
    f[~lo] = 4 / (3 * np.pi) * ((1 + e**2) * ee - (e**2 - 1) * k)
    m[~lo] = 4 / (9 * np.pi) * (e * (4 - 2 * e**2) * ee + (2 * e**3 - 5 * e + 3 / e) * k)
    return f, m


def _disc_quadrature(eps):
    """(F, M) per mu N (and R) by Gauss quadrature over the unit disc, for eps >= 2.

    The instantaneous centre then lies outside the disc and the integrand is smooth:
    Gauss-Legendre in the radius, the trapezoid rule (spectral here) in the angle.
    """
    r, wr = np.polynomial.legendre.leggauss(48)
    r, wr = 0.5 * (r + 1.0), 0.5 * wr
    th = np.arange(96) * (2 * np.pi / 96)
    x = (r[:, None] * np.cos(th)).ravel()
    y = (r[:, None] * np.sin(th)).ravel()
    w = (wr[:, None] * r[:, None] * np.full(th.size, 2 * np.pi / th.size)).ravel() / np.pi
    e = np.asarray(eps, dtype=float)[:, None]
    s = np.hypot(e - y, x)  # element speed at twist (v, omega) = (eps, 1), R = 1
    return ((e - y) / s) @ w, ((x * x + y * y - y * e) / s) @ w


_NPHI = 40_001


@functools.cache
def _surface() -> tuple[np.ndarray, np.ndarray]:
    """The reference's disc surface at ``_NPHI`` twist directions (4 s: built when used)."""
    phi = np.linspace(0.0, 0.5 * np.pi, _NPHI)  # twist direction atan2(|v|, |omega| R)
    with np.errstate(divide="ignore"):
        eps = np.tan(phi[:-1])
    f, m = np.empty(_NPHI), np.empty(_NPHI)
    low = eps <= 2.0
    f[:-1][low], m[:-1][low] = _disc_closed_form(eps[low])
    f[:-1][~low], m[:-1][~low] = _disc_quadrature(eps[~low])
    f[-1], m[-1] = 1.0, 0.0  # pure translation
    f[_NPHI // 2], m[_NPHI // 2] = 8 / (3 * np.pi), 8 / (9 * np.pi)  # eps = 1 exactly
    return f, m


def test_the_references_surface_agrees_where_its_two_methods_overlap():
    eps = np.array([2.0, 3.0, 5.0])
    f, m = _disc_closed_form(eps)  # the closed form is well conditioned here
    fq, mq = _disc_quadrature(eps)
    np.testing.assert_allclose(fq, f, rtol=1e-10)
    np.testing.assert_allclose(mq, m, rtol=1e-10)


@numba.njit
def _ls(phi, tf, tm):
    x = phi / (0.5 * np.pi) * (tf.size - 1)
    i = min(int(x), tf.size - 2)
    a = x - i
    return (1 - a) * tf[i] + a * tf[i + 1], (1 - a) * tm[i] + a * tm[i + 1]


@numba.njit
def _moreau(t, master, nsub, p, tf, tm):
    """First-order Moreau-Jean with the exact projection, by bisection on the direction.

    ``nsub`` steps per sample interval.
    """
    m, inertia, k, kt, c, ct, fk, fs, rad = p
    n = t.size
    out = np.empty((n, 3))
    q = master[0].copy()
    u = np.zeros(3)
    stuck = True
    out[0] = q
    for i in range(1, n):
        h = (t[i] - t[i - 1]) / nsub
        for j in range(nsub):
            a = (j + 0.5) / nsub
            pm = (1 - a) * master[i - 1] + a * master[i]
            vm = (master[i] - master[i - 1]) / (t[i] - t[i - 1])
            qm = q + 0.5 * h * u
            fx = -k * (qm[0] - pm[0]) + c * vm[0]
            fy = -k * (qm[1] - pm[1]) + c * vm[1]
            fm = -kt * (qm[2] - pm[2]) + ct * vm[2]
            mt, it = m + h * c, inertia + h * ct
            ufx = (m * u[0] + h * fx) / mt
            ufy = (m * u[1] + h * fy) / mt
            ufw = (inertia * u[2] + h * fm) / it
            vf, wf = math.hypot(ufx, ufy), abs(ufw)
            zf, zm = mt * vf / h, it * wf / h
            fn = fs if stuck else fk
            # inside: the ray through (zf, zm R^-1) against the curve (F, M) (bisection)
            lo, hi = 0.0, 0.5 * np.pi
            for _ in range(52):
                mid = 0.5 * (lo + hi)
                ff, mm = _ls(mid, tf, tm)
                if zm / rad * ff - zf * mm > 0.0:
                    hi = mid
                else:
                    lo = mid
            ff, mm = _ls(0.5 * (lo + hi), tf, tm)
            inside = zf <= fn * ff if zf > 0 else zm <= fn * rad * tm[0]
            if inside:
                u[:] = 0.0
                stuck = True
            else:
                ht, hr = h * fk / mt, h * fk * rad / it
                lo, hi = 0.0, 0.5 * np.pi
                for _ in range(52):
                    mid = 0.5 * (lo + hi)
                    ff, mm = _ls(mid, tf, tm)
                    va, wa = vf - ht * ff, wf - hr * mm
                    if va * math.cos(mid) - wa * rad * math.sin(mid) > 0.0:
                        lo = mid
                    else:
                        hi = mid
                ff, mm = _ls(0.5 * (lo + hi), tf, tm)
                va, wa = max(vf - ht * ff, 0.0), max(wf - hr * mm, 0.0)
                u[0] = va * ufx / vf if vf > 0 else 0.0
                u[1] = va * ufy / vf if vf > 0 else 0.0
                u[2] = wa if ufw > 0 else -wa
                stuck = False
            q = qm + 0.5 * h * u
        out[i] = q
    return out


def _reference(t, master, nsub):
    p = np.array([M, INERTIA, KR, KT, C, 2e-3, FK, FS, R])
    return _moreau(t, master, nsub, p, *_surface())


def test_coupled_lissajous_with_rotation_within_2e4_of_an_independent_reference():
    t = _t(0.5)
    master = np.column_stack(
        [
            2e-3 * np.sin(2 * np.pi * 2.0 * t),
            2e-3 * np.sin(2 * np.pi * 3.0 * t + 0.4),
            0.01 * np.sin(2 * np.pi * 1.3 * t),
        ]
    )
    r = simulate_planar(clamp(), t, master)
    # the reference at 1.25e-6 and 6.25e-7 s (80 and 160 steps a sample): first order,
    # its event errors erratic in the step, so no extrapolation: the finer run is the
    # reference once the two agree far below the tolerance
    coarse, ref = (_reference(t, master, n) for n in (80, 160))
    amp_xy = 0.5 * (ref[:, :2].max(axis=0) - ref[:, :2].min(axis=0)).max()
    amp_t = 0.5 * (ref[:, 2].max() - ref[:, 2].min())
    assert np.abs(ref - coarse)[:, :2].max() < 0.1 * TOL * amp_xy
    assert np.abs(ref - coarse)[:, 2].max() < 0.1 * TOL * amp_t
    # ... and the kernel at its default step is within the tolerance of it
    assert r.converged and r.substeps == 1 and r.stuck.any() and not r.stuck.all()
    assert np.abs(r.pose[:, :2] - ref[:, :2]).max() < TOL * amp_xy
    assert np.abs(r.pose[:, 2] - ref[:, 2]).max() < TOL * amp_t
