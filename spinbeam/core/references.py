"""Published and exact reference values, with their sources: one data module for the tests,
the validation gallery (``docs/validation.py``) and the docs.

Nondimensional quantities (uniform beam): spin parameter ``λ = Ω √(ρA L⁴/EI)``, frequency
``ω̄ = ω √(ρA L⁴/EI)``, hub radius ratio ``δ = R/L``, tip mass ratio ``μ_t = m_t/(ρAL)``, tip
rotary-inertia ratio ``j = J_t/(ρA L³)``, slenderness ``S = L √(A/I)``.

"Published" values were read in the cited publication; "exact" values solve the governing
equations to the digits shown by an independent high-accuracy method (the closed-form
frequency equation of :mod:`spinbeam.discretisation.closed_form`, Chebyshev collocation of the
strong form in
:mod:`spinbeam.discretisation.collocation`, power series), and agree with the classic tables of the
cited
publications to the digits those print. Where a source states no tolerance, a test uses half a
unit in the last printed digit.

Examples
--------
>>> from spinbeam.core.references import SOURCES, THOMSON
>>> THOMSON.values
(3.516, 22.0345, 61.6972)
>>> SOURCES["kane1987"].cite()[:48]
'T. R. Kane, R. R. Ryan, A. K. Banerjee, "Dynamic'
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "EB_EXACT",
    "FLAPWISE_EXACT",
    "FLAPWISE_PUBLISHED",
    "HINDAWI_TIP_MASS",
    "IN_PLANE_LAMBDA12",
    "PAPER_BEAMS",
    "SOURCES",
    "SOUTHWELL",
    "THOMSON",
    "TIMOSHENKO_S10",
    "Reference",
    "Source",
]


@dataclass(frozen=True)
class Source:
    """A publication."""

    authors: str
    title: str
    venue: str
    year: int
    doi: str = ""

    def cite(self) -> str:
        """One-line citation."""
        text = f'{self.authors}, "{self.title}", {self.venue}, {self.year}'
        return text + (f", doi:{self.doi}" if self.doi else "")

    def short(self) -> str:
        """``First-author et al. (year)``."""
        first = self.authors.split(",")[0].split()[-1]
        more = " et al." if self.authors.count(",") >= 2 else ""
        if self.authors.count(",") == 1 and " and " not in self.authors:
            second = self.authors.split(",")[1].split()[-1]
            more = f" & {second}"
        return f"{first}{more} ({self.year})"


SOURCES: dict[str, Source] = {
    "paper": Source(
        "(authors not legible in the surviving text)",
        "centrifugal stiffening of a rotating Timoshenko beam with a tip mass: Rayleigh–Ritz "
        "model, prescribed-torque and prescribed-velocity maneuvers",
        "Structures in Space, WIT Transactions on the Built Environment vol. 19, WIT Press "
        "(ISSN 1743-3509)",
        1996,
    ),
    "thomson": Source(
        "W. T. Thomson",
        "Theory of Vibration with Applications, 4th ed., Appendix D (cantilever eigenvalues)",
        "Prentice Hall",
        1993,
    ),
    "hindawi2017": Source(
        "(Mathematical Problems in Engineering article 1568019)",
        "Frequency equation of flexural vibrating cantilever beam considering the rotary "
        "inertial moment of an attached mass, Table 1",
        "Mathematical Problems in Engineering, vol. 2017, article 1568019, Hindawi",
        2017,
        "10.1155/2017/1568019",
    ),
    "hamza2004": Source(
        "S. M. Hamza-Cherif, A. Houmat",
        "Natural frequencies of rotating cantilever flexible beams by using the p-version of "
        "the finite element method, Table 2",
        "24th International Congress of the Aeronautical Sciences (ICAS 2004), Yokohama",
        2004,
    ),
    "wright1982": Source(
        "A. D. Wright, C. E. Smith, R. W. Thompson, S. L. Worley",
        "Vibration modes of centrifugally stiffened beams",
        "Journal of Applied Mechanics 49(1), 197–202",
        1982,
        "10.1115/1.3161966",
    ),
    "hodges1981": Source(
        "D. H. Hodges, M. J. Rutkowski",
        "Free-vibration analysis of rotating beams by a variable-order finite-element method",
        "AIAA Journal 19(11), 1459–1466",
        1981,
        "10.2514/3.7875",
    ),
    "kane1987": Source(
        "T. R. Kane, R. R. Ryan, A. K. Banerjee",
        "Dynamics of a cantilever beam attached to a moving base",
        "Journal of Guidance, Control, and Dynamics 10(2), 139–151",
        1987,
        "10.2514/3.20195",
    ),
    "cox2002": Source(
        "S. M. Cox, P. C. Matthews",
        "Exponential time differencing for stiff systems",
        "Journal of Computational Physics 176(2), 430–455",
        2002,
        "10.1006/jcph.2002.6995",
    ),
    "hochbruck2010": Source(
        "M. Hochbruck, A. Ostermann",
        "Exponential integrators",
        "Acta Numerica 19, 209–286",
        2010,
        "10.1017/S0962492910000048",
    ),
    "gerstmayr2024": Source(
        "J. Gerstmayr",
        "Exudyn – a C++-based Python package for flexible multibody systems",
        "Multibody System Dynamics 60, 533–570",
        2024,
        "10.1007/s11044-023-09937-1",
    ),
    "hairer1996": Source(
        "E. Hairer, G. Wanner",
        "Solving Ordinary Differential Equations II: Stiff and Differential-Algebraic Problems",
        "Springer Series in Computational Mathematics 14 (2nd ed.)",
        1996,
        "10.1007/978-3-642-05221-7",
    ),
    "reissner1972": Source(
        "E. Reissner",
        "On one-dimensional finite-strain beam theory: the plane problem",
        "Zeitschrift für angewandte Mathematik und Physik 23, 795–804",
        1972,
        "10.1007/BF01602645",
    ),
    "simo1985": Source(
        "J. C. Simo",
        "A finite strain beam formulation. The three-dimensional dynamic problem. Part I",
        "Computer Methods in Applied Mechanics and Engineering 49(1), 55–70",
        1985,
        "10.1016/0045-7825(85)90050-7",
    ),
}


@dataclass(frozen=True)
class Reference:
    """Reference values with their source and the tolerance the source supports."""

    values: tuple[float, ...]
    source: str  # a key of SOURCES, or "exact"
    tolerance: float  # absolute, or relative if ``relative``
    relative: bool = False
    note: str = ""

    def citation(self) -> str:
        if self.source in SOURCES:
            return SOURCES[self.source].short()
        return self.source


#: Non-rotating Euler–Bernoulli cantilever, ω̄₁..₃ (published to five digits).
THOMSON = Reference((3.5160, 22.0345, 61.6972), "thomson", 5e-5)

#: The same, exact (the frequency equation cos βL cosh βL = −1).
EB_EXACT = Reference((3.51601527, 22.0344916, 61.6972144), "exact (cos βL cosh βL = −1)", 5e-8)

#: Cantilever with a tip mass μ_t = 1, no rotary inertia (Euler–Bernoulli), ω̄₁..₅.
HINDAWI_TIP_MASS = Reference(
    (1.557298, 16.25009, 50.89584, 105.1983, 179.2320), "hindawi2017", 5e-7, relative=True
)

#: Rotating cantilever, out-of-plane (flapwise), δ = 0, no tip mass: first mode against λ,
#: as published (four decimals, truncated rather than rounded: tolerance one unit).
FLAPWISE_PUBLISHED: dict[float, float] = {
    2: 4.1373,
    4: 5.5850,
    6: 7.3603,
    8: 9.2568,
    10: 11.2023,
    50: 51.0805,
}

#: The same case, exact, three modes at each λ (Wright et al. 1982 and Hodges & Rutkowski
#: 1981 print the same values to their digits).
FLAPWISE_EXACT: dict[float, tuple[float, float, float]] = {
    0: (3.51601527, 22.0344916, 61.6972144),
    1: (3.68164681, 22.1810112, 61.8417626),
    2: (4.13731957, 22.6149220, 62.2731841),
    3: (4.79727853, 23.3202637, 62.9849675),
    4: (5.58500142, 24.2733494, 63.9667605),
    6: (7.36037302, 26.8090817, 66.6839144),
    8: (9.25683760, 29.9953819, 70.2929622),
    10: (11.2023278, 33.6403659, 74.6492946),
    12: (13.1701505, 37.6031123, 79.6144785),
}

#: Southwell coefficients of ω̄² ≈ ω̄₀² + φ λ² (flapwise): φ_k = a_k + b_k δ (exact
#: perturbation; a_k and b_k rounded to four decimals).
SOUTHWELL: tuple[tuple[float, float], ...] = (
    (1.1933, 1.5709),
    (6.4782, 8.6471),
    (17.8595, 24.9521),
)

#: In-plane (chordwise), inextensible Euler–Bernoulli, no tip mass, δ = 0, λ = 12:
#: ω̄²_in-plane = ω̄²_flapwise − λ² exactly.
IN_PLANE_LAMBDA12 = Reference(
    (5.42704928, 35.6369760, 78.7049248), "exact (ω̄²_flap − λ²)", 2e-9, relative=True
)

#: Non-rotating Timoshenko cantilever, S = 10, E/(κG) = 3.12, rotary inertia included:
#: (μ_t, j) → ω̄₁..₃ (exact, six digits).
TIMOSHENKO_S10: dict[tuple[float, float], tuple[float, float, float]] = {
    (0.0, 0.0): (3.22713, 14.46893, 31.50254),
    (1.0, 0.0): (1.47862, 11.59590, 27.61922),
    (1.0, 0.1): (1.37615, 5.50489, 15.54014),
}

#: The paper's Table 1 systems, clamped at the hub, non-rotating: height h (m) → ω₁..₃ (rad/s),
#: from the exact Timoshenko frequency equation with tip mass and tip rotary inertia.
PAPER_BEAMS: dict[float, tuple[float, float, float]] = {
    0.0725: (299.087, 2823.002, 7364.963),
    0.03625: (150.000, 1442.986, 3827.430),
    0.00725: (30.029, 290.704, 775.651),
    0.003625: (15.015, 145.385, 387.988),
}
