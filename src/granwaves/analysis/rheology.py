"""Local-rheology fits (paper Eqs. 2-3, docs/model.md, "Rheology fits") and the exponent of
omega*(phi_c - phi).

    f(phi)  = P / (rho d^2 gamma_dot^2) = b^2 / (phi_c - phi)^2            (Eq. 2)
    mu(phi) = mu_c + delta_mu / (1 + a b / (phi_c - phi))                  (Eq. 3)
    omega*  = prefactor (phi_c - phi)^exponent         (the paper finds exponent -3/2)

mu(phi) is fitted with phi_c and b fixed from the f(phi) fit, and the uncertainty of
(phi_c, b) is propagated into (mu_c, delta_mu, a) (and phi_c's into the exponent) by the
derivative of the refitted parameters. A parameter whose relative standard error exceeds
MAX_RELATIVE_STDERR, or whose covariance is not finite, is reported as not identifiable from
the phi range (value None) instead of as a number.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize

from granwaves.analysis.series import AnalysisError, check_finite
from granwaves.analysis.weighted_fit import GoodnessOfFit, goodness_of_fit

MAX_RELATIVE_STDERR = 0.5
# Above this the correlation matrix is numerically singular: the parameters are degenerate.
MAX_CORRELATION_CONDITION = 1e8
NOT_IDENTIFIABLE = "not identifiable from this phi range"


@dataclass(frozen=True)
class FitResult:
    """A least-squares fit with uncertainties.

    names: parameter names; values / stderr: {name: float, or None where not identifiable};
    covariance [n_par, n_par] (NaN where it cannot be estimated); residuals [n_points]
    (data - model, in the data's units); chi2 and dof (chi2 uses the given sigmas, or the
    residual scatter when none are given); identifiable: {name: bool}; message: a line
    saying which parameters are not identifiable and why.
    """

    names: tuple[str, ...]
    values: dict
    stderr: dict
    covariance: np.ndarray
    residuals: np.ndarray
    chi2: float
    dof: int
    identifiable: dict
    message: str

    @property
    def all_identifiable(self) -> bool:
        return all(self.identifiable.values())

    def require(self, *names: str) -> list[float]:
        """The values of `names`; AnalysisError if any is not identifiable."""
        missing = [n for n in names if not self.identifiable[n]]
        if missing:
            raise AnalysisError(f"{', '.join(missing)}: {NOT_IDENTIFIABLE} ({self.message})")
        return [self.values[n] for n in names]


def _inputs(phi, y, sigma, n_params: int, what: str):
    phi = check_finite("phi", phi)
    y = check_finite(what, y)
    if phi.ndim != 1 or phi.shape != y.shape:
        raise AnalysisError(f"phi, {what}: shapes {phi.shape}, {y.shape}; allowed: equal "
                            "one-axis arrays")
    if phi.size < n_params + 2:
        raise AnalysisError(f"phi: {phi.size} volume fractions for a {n_params}-parameter fit "
                            f"of {what}; allowed: >= {n_params + 2} (parameters + 2)")
    if np.unique(phi).size < n_params + 2:
        raise AnalysisError(f"phi: {np.unique(phi).size} distinct volume fractions; allowed: "
                            f">= {n_params + 2}")
    if np.any((phi <= 0) | (phi >= 1)):
        raise AnalysisError(f"phi: {phi!r}; allowed: 0 < phi < 1")
    if sigma is not None:
        sigma = np.broadcast_to(check_finite("sigma", sigma), phi.shape)
        if np.any(sigma <= 0):
            raise AnalysisError(f"sigma: {sigma!r}; allowed: > 0")
    return phi, y, sigma


def _result(names, popt, pcov, residuals, sigma, extra_cov=None) -> FitResult:
    dof = residuals.size - len(names)
    # Without sigmas, curve_fit scales the covariance by the residual scatter: chi2 = dof.
    chi2 = float(np.sum((residuals / sigma) ** 2)) if sigma is not None else float(dof)
    cov = np.array(pcov, dtype=float)
    if extra_cov is not None:
        cov = cov + extra_cov
    stderr = np.sqrt(np.abs(np.diag(cov)))
    finite = np.all(np.isfinite(cov))
    cond = np.inf
    if finite and np.all(stderr > 0):
        cond = np.linalg.cond(cov / np.outer(stderr, stderr))
    ident, why = {}, []
    for name, v, s in zip(names, popt, stderr, strict=True):
        rel = s / abs(v) if v != 0 else np.inf
        ok = bool(finite and np.isfinite(rel) and rel <= MAX_RELATIVE_STDERR
                  and cond <= MAX_CORRELATION_CONDITION)
        ident[name] = ok
        if not ok:
            why.append(f"{name}: relative standard error {rel:.3g}" if np.isfinite(rel)
                       else f"{name}: covariance not finite")
    if cond > MAX_CORRELATION_CONDITION:
        why.append(f"correlation matrix condition number {cond:.3g} > "
                   f"{MAX_CORRELATION_CONDITION:g}")
    message = (f"{NOT_IDENTIFIABLE}: " + "; ".join(why)) if why else "all parameters identified"
    return FitResult(
        names=tuple(names),
        values={n: (float(v) if ident[n] else None) for n, v in zip(names, popt, strict=True)},
        stderr={n: (float(s) if ident[n] else None) for n, s in zip(names, stderr, strict=True)},
        covariance=cov, residuals=residuals, chi2=chi2, dof=dof,
        identifiable=ident, message=message)


def _curve_fit(model, x, y, p0, sigma, bounds=(-np.inf, np.inf)):
    try:
        popt, pcov = optimize.curve_fit(model, x, y, p0=p0, sigma=sigma,
                                        absolute_sigma=sigma is not None, bounds=bounds,
                                        maxfev=20000)
    except (RuntimeError, ValueError) as err:
        raise AnalysisError(f"fit did not converge: {err}") from err
    return popt, pcov


def pressure_law(phi, phi_c, b):
    """f(phi) = b^2 / (phi_c - phi)^2 (Eq. 2), dimensionless P / (rho d^2 gamma_dot^2)."""
    return b**2 / (phi_c - np.asarray(phi, dtype=float)) ** 2


def friction_law(phi, mu_c, delta_mu, a, phi_c, b):
    """mu(phi) = mu_c + delta_mu / (1 + a b / (phi_c - phi)) (Eq. 3)."""
    return mu_c + delta_mu / (1 + a * b / (phi_c - np.asarray(phi, dtype=float)))


def fit_pressure(phi, reduced_pressure, sigma=None) -> FitResult:
    """Fit f(phi) to P / (rho d^2 gamma_dot^2) [n_points]; parameters (phi_c, b).

    Fitted in log f (the data span decades; sigma, if given, is the absolute error of the
    reduced pressure and enters as sigma / f). The start is exact for noise-free data:
    f^(-1/2) = (phi_c - phi) / b is linear in phi. Residuals are in reduced-pressure units.
    """
    phi, f, sigma = _inputs(phi, reduced_pressure, sigma, 2, "reduced_pressure")
    if np.any(f <= 0):
        raise AnalysisError(f"reduced_pressure: {f!r}; allowed: > 0")
    slope, intercept = np.polyfit(phi, f ** -0.5, 1)
    if slope >= 0:
        raise AnalysisError("reduced_pressure: does not grow with phi; allowed: data that "
                            "diverge towards phi_c (Eq. 2)")
    p0 = (max(-intercept / slope, phi.max() + 1e-4), -1 / slope)
    lower = (phi.max() + 1e-9, 0.0)

    def model(x, phi_c, b):
        return np.log(pressure_law(x, phi_c, b))

    log_sigma = None if sigma is None else sigma / f
    popt, pcov = _curve_fit(model, phi, np.log(f), p0, log_sigma, (lower, (1.0, np.inf)))
    resid_log = np.log(f) - model(phi, *popt)
    res = _result(("phi_c", "b"), popt, pcov, resid_log, log_sigma)
    return FitResult(**{**res.__dict__, "residuals": f - pressure_law(phi, *popt)})


def _propagate(refit, fixed, fixed_cov, rel_step=1e-4):
    """Covariance added to refit()'s parameters by the uncertainty of `fixed` (first order).

    refit(fixed_values) -> parameter vector; fixed [k]; fixed_cov [k, k].
    """
    fixed = np.asarray(fixed, dtype=float)
    cols = []
    for i in range(fixed.size):
        h = rel_step * max(abs(fixed[i]), 1e-12)
        up, down = fixed.copy(), fixed.copy()
        up[i] += h
        down[i] -= h
        cols.append((refit(up) - refit(down)) / (2 * h))
    jac = np.column_stack(cols)
    return jac @ np.asarray(fixed_cov, dtype=float) @ jac.T


def fit_friction(phi, mu, pressure_fit: FitResult, sigma=None) -> FitResult:
    """Fit mu(phi) [n_points] with phi_c, b fixed from fit_pressure; (mu_c, delta_mu, a).

    The covariance includes the propagated uncertainty of (phi_c, b).
    """
    phi, mu, sigma = _inputs(phi, mu, sigma, 3, "mu")
    phi_c, b = pressure_fit.require("phi_c", "b")
    if phi.max() >= phi_c:
        raise AnalysisError(f"phi: max {phi.max():.6g} >= phi_c={phi_c:.6g}; allowed: phi < "
                            "phi_c (the flowing side of jamming)")

    def fit(fixed):
        pc, bb = fixed
        x = pc - phi
        # Start: mu_c from the densest point, delta_mu from the spread, a b ~ typical x.
        p0 = (mu[np.argmax(phi)], max(np.ptp(mu), 1e-3) * 2, max(np.median(x) / bb, 1e-3))
        return _curve_fit(lambda p, m, d, a: friction_law(p, m, d, a, pc, bb), phi, mu,
                          p0, sigma)

    popt, pcov = fit((phi_c, b))
    extra = _propagate(lambda fx: fit(fx)[0], (phi_c, b), pressure_fit.covariance)
    resid = mu - friction_law(phi, *popt, phi_c, b)
    return _result(("mu_c", "delta_mu", "a"), popt, pcov, resid, sigma, extra)


def fit_omega_exponent(phi, omega_star, omega_star_stderr, pressure_fit: FitResult) -> FitResult:
    """Fit log omega* = log prefactor + exponent log(phi_c - phi); (prefactor, exponent).

    omega_star, omega_star_stderr [n_points] (any frequency unit, e.g. omega*/gamma_dot);
    phi_c from fit_pressure, its uncertainty propagated.
    """
    phi, omega, sigma = _inputs(phi, omega_star, omega_star_stderr, 2, "omega_star")
    if np.any(omega <= 0):
        raise AnalysisError(f"omega_star: {omega!r}; allowed: > 0")
    (phi_c,) = pressure_fit.require("phi_c")
    if phi.max() >= phi_c:
        raise AnalysisError(f"phi: max {phi.max():.6g} >= phi_c={phi_c:.6g}; allowed: phi < "
                            "phi_c")
    log_sigma = sigma / omega

    def fit(fixed):
        x = np.log(fixed[0] - phi)
        design = np.column_stack([np.ones_like(x), x]) / log_sigma[:, None]
        coef, *_ = np.linalg.lstsq(design, np.log(omega) / log_sigma, rcond=None)
        return coef, np.linalg.inv(design.T @ design)

    (log_pref, expo), cov = fit((phi_c,))
    var_phic = pressure_fit.covariance[:1, :1]
    extra = _propagate(lambda fx: fit(fx)[0], (phi_c,), var_phic)
    # parameters reported as (prefactor, exponent): d prefactor = prefactor d log prefactor
    pref = np.exp(log_pref)
    jac = np.diag([pref, 1.0])
    resid_log = np.log(omega) - (log_pref + expo * np.log(phi_c - phi))
    res = _result(("prefactor", "exponent"), (pref, expo), jac @ cov @ jac, resid_log,
                  log_sigma, jac @ extra @ jac)
    return FitResult(**{**res.__dict__,
                        "residuals": omega - pref * (phi_c - phi) ** expo})


def fit_omega_exponent_free(phi, omega_star, omega_star_stderr) -> FitResult:
    """Fit log omega* = log prefactor + exponent log(phi_c - phi) with phi_c free;
    (prefactor, exponent, phi_c). omega_star, omega_star_stderr [n_points] (> 0; their
    relative errors weigh log omega*). Started from the exponent -3/2 and phi_c 0.02 above
    the densest point; phi_c is kept above it."""
    phi, omega, sigma = _inputs(phi, omega_star, omega_star_stderr, 3, "omega_star")
    if np.any(omega <= 0):
        raise AnalysisError(f"omega_star: {omega!r}; allowed: > 0")
    log_sigma = sigma / omega

    def model(x, log_pref, expo, phi_c):
        return log_pref + expo * np.log(phi_c - x)

    start_c = phi.max() + 0.02
    p0 = (float(np.mean(np.log(omega)) + 1.5 * np.mean(np.log(start_c - phi))), -1.5, start_c)
    lower = (-np.inf, -np.inf, phi.max() + 1e-6)
    (log_pref, expo, phi_c), cov = _curve_fit(model, phi, np.log(omega), p0, log_sigma,
                                              (lower, (np.inf, np.inf, 1.0)))
    pref = np.exp(log_pref)
    jac = np.diag([pref, 1.0, 1.0])
    resid_log = np.log(omega) - model(phi, log_pref, expo, phi_c)
    res = _result(("prefactor", "exponent", "phi_c"), (pref, expo, phi_c), jac @ cov @ jac,
                  resid_log, log_sigma)
    return FitResult(**{**res.__dict__,
                        "residuals": omega - pref * (phi_c - phi) ** expo})


def with_goodness_of_fit(fit: FitResult) -> tuple[FitResult, GoodnessOfFit]:
    """The fit with its errors inflated by sqrt(chi^2/dof) where that exceeds 1
    (analysis.weighted_fit.goodness_of_fit), and the goodness of fit.

    The covariance is scaled by chi^2/dof; a parameter whose inflated relative error exceeds
    MAX_RELATIVE_STDERR becomes not identifiable (None, said in `message`). A fit whose chi2
    is not from given errors (dof = chi2 by construction) is returned as it is.
    """
    goodness = goodness_of_fit(fit.chi2, fit.dof)
    if not goodness.inflated:
        return fit, goodness
    scale = goodness.error_scale
    values, stderr, ident, why = dict(fit.values), {}, dict(fit.identifiable), []
    for name in fit.names:
        err = fit.stderr[name]
        stderr[name] = None if err is None else err * scale
        if values[name] is not None and stderr[name] / abs(values[name]) > MAX_RELATIVE_STDERR:
            why.append(f"{name}: relative standard error {stderr[name] / abs(values[name]):.3g}"
                       " after the inflation")
            values[name] = stderr[name] = None
            ident[name] = False
    message = f"{fit.message}; {goodness.message}"
    if why:
        message += f"; {NOT_IDENTIFIABLE}: " + "; ".join(why)
    return FitResult(names=fit.names, values=values, stderr=stderr,
                     covariance=fit.covariance * scale**2, residuals=fit.residuals,
                     chi2=fit.chi2, dof=fit.dof, identifiable=ident,
                     message=message), goodness
