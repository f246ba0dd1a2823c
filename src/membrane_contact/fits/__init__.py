"""Fits: from measured pressure, pole height and contact radius to the material and adhesion
constants with 95 % intervals (issue 24). One concept per module, imports running downwards::

    units       SI <-> the non-dimensional model (eq. 14): the one place of the conversion
    data        the CSV data file: read, checked (one-line errors naming file, row, column)
    spec        a config entry fits.<name>: parameters (fixed or free with bounds), noise, grid
    forward     the forward model by the package's solver (public API), cached solves
    objective   residuals, noise model, profiled deviance, finite-difference Jacobian
    estimate    least squares (reweighted), Laplace covariance, correlations
    profile     profile-likelihood intervals
    samples     importance samples of the posterior (corner plot, curve band)
    smallstrain the small-strain (Hencky / pre-stretch tension) formulas on the same data
    synthetic   synthetic data by the independent collocation route (membrane_contact.collocation)
    steps       the steps in order; ``fit(config)`` -> dataset
    results     the fit dataset and its markdown table

``from membrane_contact.fits import fit`` (also ``from membrane_contact import fit``).
"""
from .data import DataError
from .spec import FitError


def fit(*args, **kwargs):
    """:func:`membrane_contact.fits.steps.fit` (imported on use)."""
    from .steps import fit as _fit

    return _fit(*args, **kwargs)


__all__ = ["fit", "DataError", "FitError"]
