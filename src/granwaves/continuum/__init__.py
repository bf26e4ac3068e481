"""The continuum compressible model of the paper ("Continuum model"; docs/continuum.md).

Units throughout: grain density rho = 1, grain diameter d = 1, time in units of 1 / gamma_dot
of the base shear flow. So omega is omega / gamma_dot, k is k d, H is H / d, velocities are in
d gamma_dot and force densities in rho d gamma_dot^2.

- rheology_law: the local rheology f(phi), mu(phi), g and its bounds;
- linearised:   the linear operator of the perturbations about simple shear;
- dispersion:   transverse and sagittal plane waves, omega(k) and k(omega);
- asymptotics:  the paper's closed forms near phi_c (and the corrected ones);
- forced:       the forced response between no-slip walls, resonance curves;
- base_state:   the forced response and the free modes on a measured base state (profiles of
                phi and shear rate, wall slip), per run;
- periodic:     the uniform model in a periodic (Lees-Edwards) cell: the modes k_n = 2 pi n /
                L_z, their Q and polarisation, and the forced response, exact for this state;
- fit:          the fit of the bulk viscosity g to measured resonance amplitudes.
"""
