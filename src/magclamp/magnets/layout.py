"""Magnet layouts: cylinders of a grade and size, placed on the master and the slave."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._validation import check_scalar
from ..errors import InputError

__all__ = ["GRADES", "MU0", "CylinderMagnet", "MagnetLayout"]

MU0 = 4e-7 * math.pi

#: Typical remanence (T) of sintered NdFeB grades, the middle of the usual range.
GRADES: dict[str, float] = {
    "N35": 1.19,
    "N38": 1.24,
    "N40": 1.27,
    "N42": 1.30,
    "N45": 1.35,
    "N48": 1.40,
    "N50": 1.43,
    "N52": 1.46,
}


@dataclass(frozen=True)
class CylinderMagnet:
    """An axially magnetised cylinder, its axis normal to the panel. SI units.

    Parameters
    ----------
    diameter, height : float
        Size in m, > 0.
    polarization : float
        Magnetic polarisation ``J`` in T (remanence ``B_r``), > 0.
    position : (float, float)
        In-plane position of the axis in m, relative to the module's centre.
    polarity : int
        +1 or -1: the sign of the magnetisation along the common axis. A master and a
        slave magnet of equal polarity attract.
    """

    diameter: float
    height: float
    polarization: float
    position: tuple[float, float] = (0.0, 0.0)
    polarity: int = 1

    def __post_init__(self) -> None:
        check_scalar("diameter", self.diameter, "m", gt=0.0)
        check_scalar("height", self.height, "m", gt=0.0)
        check_scalar("polarization", self.polarization, "T", gt=0.0)
        if self.polarity not in (1, -1):
            raise InputError(f"`polarity` must be +1 or -1; got {self.polarity!r}.")

    @classmethod
    def from_grade(
        cls,
        grade: str,
        diameter: float,
        height: float,
        position: tuple[float, float] = (0.0, 0.0),
        polarity: int = 1,
    ) -> CylinderMagnet:
        """A magnet of an NdFeB grade (``"N42"`` ...), see :data:`GRADES`.

        Parameters
        ----------
        grade : str
            NdFeB grade, a key of :data:`GRADES` (``"N42"`` ...).
        diameter, height : float
            Size in m, > 0.
        position : (float, float)
            In-plane position of the axis in m.
        polarity : int
            +1 or -1.
        """
        key = grade.upper()
        if key not in GRADES:
            raise InputError(f"unknown grade {grade!r}; known: {', '.join(GRADES)}.")
        return cls(diameter, height, GRADES[key], position, polarity)


@dataclass(frozen=True)
class MagnetLayout:
    """The magnets of the master and of the slave, facing each other across the gap.

    Attributes
    ----------
    master, slave : tuple of CylinderMagnet
    recess : float
        Extra distance in m between magnet faces beyond the module-to-module gap (magnets
        set back in their housings, both sides together), >= 0.
    name : str
    """

    master: tuple[CylinderMagnet, ...]
    slave: tuple[CylinderMagnet, ...]
    recess: float = 0.0
    name: str = "custom"

    def __post_init__(self) -> None:
        if not self.master or not self.slave:
            raise InputError("a layout needs at least one master and one slave magnet.")
        check_scalar("recess", self.recess, "m", ge=0.0)

    @classmethod
    def pair(
        cls,
        diameter: float = 12.7e-3,
        height: float = 12.7e-3,
        polarization: float = 1.3,
        *,
        recess: float = 0.0,
    ) -> MagnetLayout:
        """One master magnet facing one equal slave magnet.

        Parameters
        ----------
        diameter, height : float
            Each magnet's size in m.
        polarization : float
            Polarisation ``J`` in T.
        recess : float
            Extra face distance beyond the gap, m.
        """
        m = CylinderMagnet(diameter, height, polarization)
        return cls((m,), (m,), recess, "pair")

    @classmethod
    def clamp(
        cls,
        diameter: float = 12.7e-3,
        height: float = 12.7e-3,
        polarization: float = 1.3,
        *,
        set_radius: float = 40e-3,
        spacing: float | None = None,
        recess: float = 0.0,
        per_set: int = 3,
    ) -> MagnetLayout:
        """The paper's layout: three sets of three magnets at the corners of a triangle.

        Parameters
        ----------
        diameter, height, polarization : float
            Each magnet's size (m) and polarisation (T).
        set_radius : float
            Distance in m from the cutter axis to the centre of each set.
        spacing : float, optional
            Centre-to-centre distance in m of the magnets within a set; default
            ``1.1 * diameter`` (nearly touching).
        recess : float
            See :class:`MagnetLayout`.
        per_set : int
            Magnets in each set (1 to 8), on a circle through the set's centre at the
            ``spacing`` from each other (the paper's: 3, a triangle).

        Notes
        -----
        The paper (Fig. 2) shows the arrangement but publishes no dimensions; these
        defaults are placeholders to be calibrated (:mod:`magclamp.calibration`).
        """
        check_scalar("set_radius", set_radius, "m", gt=0.0)
        d = (
            1.1 * diameter
            if spacing is None
            else check_scalar("spacing", spacing, "m", ge=diameter)
        )
        if isinstance(per_set, bool) or not isinstance(per_set, int) or not 1 <= per_set <= 8:
            raise InputError(f"`per_set` must be a whole number 1-8; got {per_set!r}.")
        # on the circle through the set's centre, ``d`` apart (a triangle: d / sqrt 3)
        r_in = (
            d / math.sqrt(3.0)
            if per_set == 3
            else (0.0 if per_set == 1 else d / (2.0 * math.sin(math.pi / per_set)))
        )
        mags = []
        for i in range(3):
            phi = math.pi / 2 + 2 * math.pi * i / 3
            cx, cy = set_radius * math.cos(phi), set_radius * math.sin(phi)
            for j in range(per_set):
                psi = phi + 2 * math.pi * j / per_set
                mags.append(
                    CylinderMagnet(
                        diameter,
                        height,
                        polarization,
                        (cx + r_in * math.cos(psi), cy + r_in * math.sin(psi)),
                    )
                )
        return cls(tuple(mags), tuple(mags), recess, "clamp")
