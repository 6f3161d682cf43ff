"""The viscous Poisson ratio of a sintering compact in a rigid die (continuum formulas; standard
library only).

A sintering compact flows as an isotropic linear viscous body (Bordia & Scherer, Acta Metall. 36
(1988) 2393): with shear viscosity G_p and bulk viscosity K_p,
    rate of strain = s / (2 G_p) + (sigma_m - sigma_s) / (3 K_p) I,     s = sigma - sigma_m I,
sigma_s the sintering stress. Its viscous Poisson ratio is, as for an elastic body,
    nu_v = -(lateral / axial rate) under uniaxial stress = (3 K_p - 2 G_p) / (2 (3 K_p + G_p)).
In a rigid die (no lateral rate) the same law gives, with sigma_s << the punch pressure,
    sigma_r / sigma_z = (3 K_p - 2 G_p) / (3 K_p + 4 G_p) = nu_v / (1 - nu_v),
so nu_v = sigma_r / (sigma_r + sigma_z), measured from the RVE stress, sigma_r = (sigma_xx + sigma_yy) / 2.

Skorohod's model as Olevsky writes it (Mater. Sci. Eng. R 23 (1998) 41, with the linear
viscous sigma(W) = 2 eta_0 W): sigma_ij = 2 eta_0 [phi e'_ij + psi e I] + P_L I, i.e. G_p = eta_0 phi,
K_p = 2 eta_0 psi, with the normalised shear and bulk viscosities of porosity theta
    phi = (1 - theta)^2,   psi = (2/3) (1 - theta)^3 / theta.
Then nu_v = (6 psi - 2 phi) / (12 psi + 2 phi) = (3 psi - phi) / (6 psi + phi); with rho = 1 - theta,
psi / phi = (2/3) rho / (1 - rho) gives nu_v = (3 rho - 1) / (3 rho + 1) and sigma_r / sigma_z = (3 rho - 1) / 2
(0 at rho = 1/3, 1/2 and 1 at full density).

Scherer's cylinder model (the low-density end), as Bordia & Scherer (1988) give it:
    nu_v = (1/2) sqrt(rho / (3 - 2 rho)).
"""

import math


def skorohod_olevsky_moduli(density):
    """(phi, psi): Skorohod's normalised shear and bulk viscosities at relative DENSITY (0 < density < 1)."""
    theta = 1.0 - density
    return (1.0 - theta) ** 2, (2.0 / 3.0) * (1.0 - theta) ** 3 / theta


def skorohod_olevsky_viscous_poisson(density):
    """nu_v = (3 psi - phi) / (6 psi + phi) of Skorohod's porous body (G_p = eta_0 phi, K_p = 2 eta_0 psi)."""
    if not 0.0 < density < 1.0:
        return 0.5 if density == 1.0 else math.nan
    phi, psi = skorohod_olevsky_moduli(density)
    return (3.0 * psi - phi) / (6.0 * psi + phi)


def scherer_viscous_poisson(density):
    """nu_v = sqrt(rho / (3 - 2 rho)) / 2, Scherer's cylinder model as Bordia & Scherer (1988) give it."""
    if not 0.0 < density <= 1.0:
        return math.nan
    return 0.5 * math.sqrt(density / (3.0 - 2.0 * density))


def die_ratio(nu):
    """sigma_r / sigma_z of a linear viscous body of viscous Poisson ratio NU in a rigid die."""
    return nu / (1.0 - nu)


def viscous_poisson_from_die(radial, axial):
    """nu_v = sigma_r / (sigma_r + sigma_z) from the radial and axial stresses in a rigid die."""
    total = radial + axial
    return radial / total if total != 0.0 else math.nan
