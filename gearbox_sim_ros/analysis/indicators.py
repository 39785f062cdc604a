"""Time-domain condition indicators of a vibration record.

All functions take an array ``x`` (any unit, typically m/s^2) and reduce along
``axis`` (default: the last one), in the style of :mod:`scipy.stats`. The
moment-based statistics use the plain (biased, "population") moment
estimators, because that is how the gearbox literature defines FM4, NA4, M6A
etc. (Lebold et al. 2000) and the indicators here must agree with those.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "rms",
    "peak",
    "peak_to_peak",
    "crest_factor",
    "skewness",
    "kurtosis",
    "standardized_moment",
]


def rms(x: ArrayLike, axis: int = -1) -> NDArray[np.float64] | float:
    """Root-mean-square value, ``sqrt(mean(x**2))``.

    The mean is *not* removed: RMS is the overall vibration level, including
    any offset (remove it beforehand if the sensor has a DC bias).

    Parameters
    ----------
    x : array_like
        Signal, any unit.
    axis : int
        Axis along which to reduce.

    Returns
    -------
    float or ndarray
        RMS, same unit as ``x``. A sinusoid of amplitude A gives A/sqrt(2).
    """
    a = np.moveaxis(np.asarray(x, dtype=float), axis, -1)
    # the squares summed without a temporary the size of x (for a 30 s run's
    # channels, 12 MB each: a tenth of `gearbox-sim simulate`'s summary time)
    return np.sqrt(np.einsum("...i,...i->...", a, a) / a.shape[-1])


def peak(x: ArrayLike, axis: int = -1) -> NDArray[np.float64] | float:
    """Peak value, ``max(|x|)`` (same unit as ``x``)."""
    return np.max(np.abs(np.asarray(x, dtype=float)), axis=axis)


def peak_to_peak(x: ArrayLike, axis: int = -1) -> NDArray[np.float64] | float:
    """Peak-to-peak value, ``max(x) - min(x)`` (same unit as ``x``)."""
    return np.ptp(np.asarray(x, dtype=float), axis=axis)


def crest_factor(x: ArrayLike, axis: int = -1) -> NDArray[np.float64] | float:
    """Crest factor, ``peak(x) / rms(x)`` (dimensionless).

    A sinusoid gives sqrt(2); impulsive signals give large values. Neither
    peak nor RMS is mean-removed, so the two stay consistent.
    """
    return peak(x, axis=axis) / rms(x, axis=axis)


def standardized_moment(x: ArrayLike, order: int, axis: int = -1) -> NDArray[np.float64] | float:
    """Standardised central moment ``m_k / m_2**(k/2)`` (dimensionless).

    ``m_k = mean((x - mean(x))**k)`` is the biased sample central moment.
    This is the common form of skewness (k=3), kurtosis (k=4) and of the
    gear metrics FM4 (k=4) and M6A (k=6) in Lebold et al. (2000), where
    ``N * sum(d**k) / (sum(d**2))**(k/2)`` equals ``m_k / m_2**(k/2)`` for k=4
    and ``N**2 * sum(d**6) / (sum(d**2))**3`` equals it for k=6.

    Parameters
    ----------
    x : array_like
        Signal.
    order : int
        Moment order k (>= 2).
    axis : int
        Axis along which to reduce.
    """
    if order < 2:
        raise ValueError(f"order must be >= 2, got {order}")
    a = np.asarray(x, dtype=float)
    d = a - np.mean(a, axis=axis, keepdims=True)
    d2 = d * d
    m2 = np.mean(d2, axis=axis)
    # d**k by products of d*d: numpy's float power is ~15x slower, and the
    # per-chunk statistics of the live node compute this for every chunk
    dk = d2 if order % 2 == 0 else d2 * d
    for _ in range(order // 2 - 1):
        dk = dk * d2
    mk = np.mean(dk, axis=axis)
    return mk / m2 ** (order / 2.0)


def skewness(x: ArrayLike, axis: int = -1) -> NDArray[np.float64] | float:
    """Skewness ``m_3 / m_2**1.5`` (dimensionless; 0 for symmetric signals)."""
    return standardized_moment(x, 3, axis=axis)


def kurtosis(x: ArrayLike, axis: int = -1) -> NDArray[np.float64] | float:
    """Kurtosis ``m_4 / m_2**2`` -- *non-excess* (Pearson) form.

    Gaussian noise gives 3, a sinusoid 1.5, a square wave 1; impulsive
    (faulty-bearing or chipped-tooth) signals give values well above 3. This
    is the convention of FM4/NA4 in the gear-diagnostics literature, so no 3
    is subtracted (``scipy.stats.kurtosis`` subtracts 3 by default).
    """
    return standardized_moment(x, 4, axis=axis)
