"""The data of Mahmud, Mayer & Baron (2015), with provenance, and what they imply.

Source: A. Mahmud, J. R. R. Mayer, L. Baron, "Modeling of Laterally Sliding Motion of a
Magnetic Clamp", Advances in Acoustics and Vibration 2015, 707043 (CC BY),
doi:10.1155/2015/707043. Values are as printed; every derived value is computed here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from .parameters import ClampParameters

__all__ = [
    "EQ14",
    "FRICTION_COEFFICIENT",
    "MASS",
    "TABLE1",
    "TABLE2",
    "Table1Row",
    "Table2Row",
    "errata",
    "paper_clamp",
    "summary",
    "table1_rows",
]

CITATION = "Mahmud, Mayer & Baron (2015), Adv. Acoust. Vib. 2015:707043"

#: Slave mass in kg, "measured on a weighing scale" (Section 3).
MASS = 0.67
#: Kinetic friction coefficient, polyoxymethylene pad on aluminium (Section 3, ref. [13]).
FRICTION_COEFFICIENT = 0.17
#: Static test of Eq. (8): spring-balance force (N) for a lateral displacement (m), 5 mm gap.
EQ8_FORCE = 43.51
EQ8_DISPLACEMENT = 0.003


@dataclass(frozen=True)
class Table1Row:
    """One row of Table 1 (impact-hammer identification, no plate, string rig). SI."""

    gap: float
    omega_n: float
    stiffness: float
    zeta: float
    damping: float

    @property
    def stiffness_recomputed(self) -> float:
        """``omega_n^2 m`` (Eq. 12) from the printed ``omega_n``, N/m."""
        return self.omega_n**2 * MASS

    @property
    def damping_recomputed(self) -> float:
        """``2 sqrt(K m) zeta`` (Eq. 13) from the printed, rounded ``zeta``, N s/m."""
        return 2.0 * math.sqrt(self.stiffness * MASS) * self.zeta


#: Table 1, gaps 5-14 mm.
TABLE1: tuple[Table1Row, ...] = (
    Table1Row(5e-3, 149.46, 14967.0, 0.0045, 0.9090),
    Table1Row(7e-3, 108.38, 7870.0, 0.0047, 0.6869),
    Table1Row(9e-3, 80.50, 4342.0, 0.0034, 0.3627),
    Table1Row(11e-3, 68.05, 3103.0, 0.0034, 0.3096),
    Table1Row(14e-3, 61.04, 2497.0, 0.0016, 0.1307),
)


@dataclass(frozen=True)
class Table2Row:
    """One row of Table 2 (plate between the modules). SI.

    ``stiffness_source`` says where the stiffness for this gap comes from.
    """

    plate_thickness: float
    pad_thickness: float
    gap: float
    axial_force: float
    friction_force: float
    stiffness: float
    stiffness_source: str

    @property
    def breakaway_amplitude(self) -> float:
        """``4 F_k / (pi K)``: master amplitude below which Eq. (6) has no solution, m."""
        return 4.0 * self.friction_force / (math.pi * self.stiffness)


#: Table 2 with the stiffness the paper used (or would have used) at each gap.
TABLE2: tuple[Table2Row, ...] = (
    Table2Row(2.54e-3, 2.5e-3, 5.04e-3, 66.64, 11.3, 14966.0, "Eq. (14), validation at 5.04 mm"),
    Table2Row(
        5.05e-3,
        2.5e-3,
        7.55e-3,
        50.96,
        8.66,
        7870.0,
        "Table 1 row 7 mm, as the paper used for the 7.55 mm validation",
    ),
    Table2Row(
        6.22e-3,
        2.5e-3,
        8.72e-3,
        41.16,
        6.99,
        4342.0,
        "Table 1 row 9 mm, nearest row (the paper's convention; not used in the paper)",
    ),
    Table2Row(
        6.70e-3,
        2.5e-3,
        9.20e-3,
        38.24,
        6.50,
        4342.0,
        "Table 1 row 9 mm, nearest row (the paper's convention; not used in the paper)",
    ),
)

#: Eq. (14): the 5.04 mm validation transfer function's mass and stiffness.
EQ14 = {"mass": MASS, "stiffness": 1.4966e4, "friction_force": 11.3, "gap": 5.04e-3}


def paper_clamp() -> ClampParameters:
    """The paper's clamp at the 5.04 mm gap: Eq. (14), Table 1 (5 mm) damping, Table 2 friction.

    Examples
    --------
    >>> p = paper_clamp()
    >>> p.mass, p.stiffness, p.damping, p.friction_force
    (0.67, 14966.0, 0.909, 11.3)
    """
    return ClampParameters(
        mass=MASS,
        stiffness=EQ14["stiffness"],
        damping=TABLE1[0].damping,
        friction_force=EQ14["friction_force"],
    )


def axial_force_fit() -> tuple[float, float]:
    """Exponential fit ``F_z = A exp(-g / L)`` of Table 2 (least squares on ``ln F_z``).

    Returns
    -------
    A, L : float
        Amplitude in N and decay length in m.
    """
    from .curves import fit_exponential

    fit = fit_exponential([r.gap for r in TABLE2], [r.axial_force for r in TABLE2])
    return float(fit.params[0]), float(fit.params[1])


def errata() -> list[dict[str, str]]:
    """What the paper gets wrong or leaves implicit, each with the evidence."""
    a, length = axial_force_fit()
    k_from_fz = [a * math.exp(-r.gap / length) / (2.0 * length) for r in TABLE1]
    ratio = [row.stiffness / k for row, k in zip(TABLE1, k_from_fz, strict=True)]
    k8 = EQ8_FORCE / EQ8_DISPLACEMENT
    r0 = TABLE1[0]
    return [
        {
            "where": "Eq. (5)/(6)",
            "what": "The square root is drawn over |1 - r^2|. The textbook form (Inman) is "
            "X = sqrt(Y^2 - (4 F_k/(pi K))^2) / |1 - r^2|: with no friction the printed "
            "form gives Y/sqrt|1 - r^2| instead of Y/|1 - r^2| and falls as Y/r, not "
            "Y/r^2, at high frequency. magclamp uses the textbook form by default "
            "(formula='paper' reproduces the printed one).",
        },
        {
            "where": "Eq. (6)",
            "what": "Below the breakaway amplitude 4 F_k/(pi K) (0.96 mm at the 5.04 mm gap) "
            "there is no real solution; the linearised model cannot describe the "
            "motion there. The paper does not say so; magclamp reports 'no motion'.",
        },
        {
            "where": "Eq. (4)-(7)",
            "what": "The equivalent-damping linearisation misses stick-slip: where the motion "
            "has stops (hand motion of a few hertz) it is off by up to ~40 % against "
            "the exact Coulomb solution (2 mm at 2 Hz: 1.77 mm vs 1.26 mm).",
        },
        {
            "where": "Eq. (7)",
            "what": "C_eq stands in the numerator, i.e. friction is modelled as a damper "
            "between master and slave; friction acts between slave and panel, and the "
            "amplitude formula (5) assumes it does. coupling='grounded' gives the "
            "consistent form (C s + K)/(m s^2 + (C + C_eq) s + K).",
        },
        {
            "where": "Eq. (5)",
            "what": "The driving force is taken as r1 K_r; for base excitation through spring "
            "and damper it is Y sqrt(K^2 + (C omega)^2) (Hundal 1979), the same only "
            "when the viscous damping is negligible.",
        },
        {
            "where": "Eq. (8)",
            "what": f"43.51 N / 3 mm = {k8:.0f} N/m; the text rounds it to 14500 N/m and Eq. (8) "
            f"uses 1.4504E+04 N/m, giving omega_n = {math.sqrt(1.4504e4 / MASS):.2f} rad/s.",
        },
        {
            "where": "Eq. (11)-(12)",
            "what": "sqrt(4 pi^2 + delta^2) / T is omega_n, not omega_d (delta = zeta omega_n T "
            "and "
            "2 pi = omega_d T give 4 pi^2 + delta^2 = omega_n^2 T^2); Eq. (12) then divides "
            "by sqrt(1 - zeta^2) once more, overestimating omega_n by that factor: 1e-5 at "
            "zeta = 0.0045, 0.5 % at zeta = 0.1. method='paper' reproduces it as printed.",
        },
        {
            "where": "Table 1",
            "what": "K = omega_n^2 m reproduces the printed stiffness to 1 N/m in every row, but "
            "the printed C follows from unrounded zeta: at 5 mm "
            f"2 sqrt(K m) 0.0045 = {r0.damping_recomputed:.4f}, printed 0.9090 "
            f"(zeta = {r0.damping / (2 * math.sqrt(r0.stiffness * MASS)):.5f}).",
        },
        {
            "where": "Eq. (14)",
            "what": "Uses K = 1.4966E+04 N/m where Table 1 gives 14967 N/m (rounding).",
        },
        {
            "where": "Section 4, 7.55 mm validation",
            "what": "K = 7870 N/m is the 7 mm row of Table 1, not a value at 7.55 mm.",
        },
        {
            "where": "Tables 1 and 2",
            "what": "For rigid magnets K_r = -1/2 dF_z/dg (zero-trace stiffness, Earnshaw). An "
            f"exponential fit of Table 2, F_z = {a:.1f} exp(-g / {length * 1e3:.2f} mm) N, "
            "implies K_r = "
            + "/".join(f"{k:.0f}" for k in k_from_fz)
            + " N/m at 5/7/9/11/14 mm; Table 1 reports "
            + "/".join(f"{x:.1f}" for x in ratio)
            + " times that, flattening at large "
            "gaps. The string rig of Table 1 may add stiffness of its own. The two "
            "tables cannot both describe one magnet geometry.",
        },
        {
            "where": "Section 3 and 4",
            "what": "The measured recordings are not published; the R^2 values (0.89 at "
            "5.04 mm, 0.834 at 7.55 mm) cannot be reproduced. The magnet dimensions "
            "and grade are not published either.",
        },
    ]


def table1_rows(s: dict[str, Any]) -> list[list[float]]:
    """Table 1 as printed and recomputed, one row per gap (gap in mm), from :func:`summary`.

    Parameters
    ----------
    s : dict
        ``summary()``.
    """
    keys = ("omega_n", "stiffness", "zeta", "damping", "stiffness_recomputed",
            "damping_recomputed")  # fmt: skip
    return [[r["gap"] * 1e3, *(r[k] for k in keys)] for r in s["table1"]]


def table2_rows(s: dict[str, Any], *, sources: bool = False) -> list[list[Any]]:
    """Table 2 with the stiffness used at each gap and the breakaway amplitude (mm).

    Parameters
    ----------
    s : dict
        ``summary()``.
    sources : bool
        End each row with where its stiffness comes from.
    """
    return [
        [r["plate_thickness"] * 1e3, r["gap"] * 1e3, r["axial_force"], r["friction_force"],
         r["friction_recomputed"], r["stiffness"], r["breakaway_amplitude"] * 1e3,
         *([r["stiffness_source"]] if sources else [])]
        for r in s["table2"]
    ]  # fmt: skip


def summary() -> dict[str, Any]:
    """The paper's data and derived values as a JSON-ready dict in SI (``magclamp paper``)."""
    return {
        "source": CITATION,
        "mass": MASS,
        "friction_coefficient": FRICTION_COEFFICIENT,
        "table1": [
            {
                "gap": r.gap,
                "omega_n": r.omega_n,
                "stiffness": r.stiffness,
                "zeta": r.zeta,
                "damping": r.damping,
                "stiffness_recomputed": r.stiffness_recomputed,
                "damping_recomputed": r.damping_recomputed,
            }
            for r in TABLE1
        ],
        "eq8": {
            "force": EQ8_FORCE,
            "displacement": EQ8_DISPLACEMENT,
            "stiffness": EQ8_FORCE / EQ8_DISPLACEMENT,
            "omega_n": math.sqrt(EQ8_FORCE / EQ8_DISPLACEMENT / MASS),
        },
        "table2": [
            {
                "plate_thickness": r.plate_thickness,
                "pad_thickness": r.pad_thickness,
                "gap": r.gap,
                "axial_force": r.axial_force,
                "friction_force": r.friction_force,
                "friction_recomputed": FRICTION_COEFFICIENT * r.axial_force,
                "stiffness": r.stiffness,
                "stiffness_source": r.stiffness_source,
                "breakaway_amplitude": r.breakaway_amplitude,
            }
            for r in TABLE2
        ],
        "eq14": dict(EQ14),
        "errata": errata(),
    }
