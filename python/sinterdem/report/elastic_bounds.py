"""Effective elastic moduli of isotropic composites and porous solids (generic formulas).

Phases are (volume_fraction, young_modulus, poisson_ratio); a pore phase is (fraction, 0, 0).

- Hashin, Z. and Shtrikman, S. (1963), "A variational approach to the theory of the elastic
  behaviour of multiphase materials", J. Mech. Phys. Solids 11, 127-140: bounds on the bulk and
  shear moduli of an isotropic mixture, in the form for many phases that uses the largest (upper)
  or smallest (lower) K and mu of the phases (Berryman, in Rock Physics and Phase Relations,
  AGU 1995, 205-228):
      K_HS = [sum f_i / (K_i + 4/3 mu_m)]^-1 - 4/3 mu_m,
      mu_HS = [sum f_i / (mu_i + z_m)]^-1 - z_m,   z_m = mu_m/6 (9 K_m + 8 mu_m)/(K_m + 2 mu_m).
  With pores the lower bound is 0; the upper bound is the stiffest a porous body of these phases
  can be.
- Ramakrishnan, N. and Arunachalam, V. S. (1993), "Effective elastic moduli of porous ceramic
  materials", J. Am. Ceram. Soc. 76, 2745-2752: a solid of E0, nu0 with pore fraction p,
      E = E0 (1 - p)^2 / (1 + (2 - 3 nu0) p),
      nu = (4 nu0 + 3 p - 7 nu0 p) / (4 (1 + 2 p - 3 nu0 p)).
"""

import math


def bulk_shear(young, poisson):
    """K and mu of an isotropic solid."""
    return young / (3.0 * (1.0 - 2.0 * poisson)), young / (2.0 * (1.0 + poisson))


def young_poisson(bulk, shear):
    """E and nu from K and mu (0, 0 for a void)."""
    if bulk <= 0.0 and shear <= 0.0:
        return 0.0, 0.0
    return 9.0 * bulk * shear / (3.0 * bulk + shear), (3.0 * bulk - 2.0 * shear) / (2.0 * (3.0 * bulk + shear))


def _hs(phases, k_m, mu_m):
    parts = [(f,) + (bulk_shear(e, nu) if e > 0.0 else (0.0, 0.0)) for f, e, nu in phases]
    total = sum(f for f, _, _ in parts)
    parts = [(f / total, k, mu) for f, k, mu in parts]
    z = mu_m / 6.0 * (9.0 * k_m + 8.0 * mu_m) / (k_m + 2.0 * mu_m) if k_m + 2.0 * mu_m > 0.0 else 0.0
    if mu_m == 0.0 and any(k == 0.0 for f, k, _ in parts if f > 0.0):
        return 0.0, 0.0
    k = 1.0 / sum(f / (kk + 4.0 / 3.0 * mu_m) for f, kk, _ in parts) - 4.0 / 3.0 * mu_m
    if z == 0.0 and any(mu == 0.0 for f, _, mu in parts if f > 0.0):
        mu = 0.0
    else:
        mu = 1.0 / sum(f / (m + z) for f, _, m in parts) - z
    return k, mu


def hashin_shtrikman(phases):
    """(E, nu) of the upper and the lower Hashin-Shtrikman bounds: ((E+, nu+), (E-, nu-))."""
    moduli = [bulk_shear(e, nu) if e > 0.0 else (0.0, 0.0) for _, e, nu in phases]
    upper = _hs(phases, max(k for k, _ in moduli), max(mu for _, mu in moduli))
    lower = _hs(phases, min(k for k, _ in moduli), min(mu for _, mu in moduli))
    return young_poisson(*upper), young_poisson(*lower)


def ramakrishnan_arunachalam(young0, poisson0, porosity):
    """(E, nu) of a solid (E0, nu0) with pore fraction p."""
    p = porosity
    e = young0 * (1.0 - p) ** 2 / (1.0 + (2.0 - 3.0 * poisson0) * p)
    nu = (4.0 * poisson0 + 3.0 * p - 7.0 * poisson0 * p) / (4.0 * (1.0 + 2.0 * p - 3.0 * poisson0 * p))
    return e, nu


def dense_composite(phases):
    """(E, nu) of the pore-free mixture of the solid phases: the mean of its HS bounds (for phases
    of similar stiffness, as NiAl and Al2O3, the two are within a few per cent)."""
    (eu, nuu), (el, nul) = hashin_shtrikman(phases)
    return 0.5 * (eu + el), 0.5 * (nuu + nul)


def finite(*values):
    return all(isinstance(v, (int, float)) and math.isfinite(v) for v in values)
