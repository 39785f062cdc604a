"""The modified Bessel function I0 without scipy: the Kaiser window of the decimation FIR.

Importing ``scipy.special`` costs about a fifth of a second, more than the rest of
a cached start-up's own work, for one function evaluated at a few hundred points
once per simulator. This is the same algorithm as Cephes' ``i0`` (S. L. Moshier,
Cephes Math Library, 1984-2000; scipy's ``special.i0`` is a port of it):
Chebyshev expansions of ``exp(-x) I0(x)`` on [0, 8] and of
``exp(-x) sqrt(x) I0(x)`` on (8, inf), evaluated by Clenshaw's recurrence in the
same order with the C library's ``exp``, so its values are scipy's bit for bit
(test_startup.py checks them). numpy's ``i0`` has the same coefficients but
its vectorised ``exp`` differs in the last bit at a few percent of the points.
"""

from __future__ import annotations

import math

import numpy as np

# Chebyshev coefficients of exp(-x) I0(x) in the variable x / 2 - 2, for 0 <= x <= 8 (Cephes)
_COEFFS_SMALL = (
    -4.41534164647933937950e-18, 3.33079451882223809783e-17, -2.43127984654795469359e-16,
    1.71539128555513303061e-15, -1.16853328779934516808e-14, 7.67618549860493561688e-14,
    -4.85644678311192946090e-13, 2.95505266312963983461e-12, -1.72682629144155570723e-11,
    9.67580903537323691224e-11, -5.18979560163526290666e-10, 2.65982372468238665035e-09,
    -1.30002500998624804212e-08, 6.04699502254191894932e-08, -2.67079385394061173391e-07,
    1.11738753912010371815e-06, -4.41673835845875056359e-06, 1.64484480707288970893e-05,
    -5.75419501008210370398e-05, 1.88502885095841655729e-04, -5.76375574538582365885e-04,
    1.63947561694133579842e-03, -4.32430999505057594430e-03, 1.05464603945949983183e-02,
    -2.37374148058994688156e-02, 4.93052842396707084878e-02, -9.49010970480476444210e-02,
    1.71620901522208775349e-01, -3.04682672343198398683e-01, 6.76795274409476084995e-01,
)  # fmt: skip
# Chebyshev coefficients of exp(-x) sqrt(x) I0(x) in the variable 32 / x - 2, for x > 8 (Cephes)
_COEFFS_LARGE = (
    -7.23318048787475395456e-18, -4.83050448594418207126e-18, 4.46562142029675999901e-17,
    3.46122286769746109310e-17, -2.82762398051658348494e-16, -3.42548561967721913462e-16,
    1.77256013305652638360e-15, 3.81168066935262242075e-15, -9.55484669882830764870e-15,
    -4.15056934728722208663e-14, 1.54008621752140982691e-14, 3.85277838274214270114e-13,
    7.18012445138366623367e-13, -1.79417853150680611778e-12, -1.32158118404477131188e-11,
    -3.14991652796324136454e-11, 1.18891471078464383424e-11, 4.94060238822496958910e-10,
    3.39623202570838634515e-09, 2.26666899049817806459e-08, 2.04891858946906374183e-07,
    2.89137052083475648297e-06, 6.88975834691682398426e-05, 3.36911647825569408990e-03,
    8.04490411014108831608e-01,
)  # fmt: skip


def _chebyshev_series(x: float, coefficients: tuple[float, ...]) -> float:
    """Clenshaw's recurrence for a Chebyshev series, highest coefficient first."""
    b0, b1, b2 = coefficients[0], 0.0, 0.0
    for c in coefficients[1:]:
        b2 = b1
        b1 = b0
        b0 = x * b1 - b2 + c
    return 0.5 * (b0 - b2)


def _i0(x: float) -> float:
    x = abs(x)
    if x <= 8.0:
        return math.exp(x) * _chebyshev_series(x / 2.0 - 2.0, _COEFFS_SMALL)
    return math.exp(x) * _chebyshev_series(32.0 / x - 2.0, _COEFFS_LARGE) / math.sqrt(x)


def bessel_i0(x: np.ndarray | float) -> np.ndarray:
    """Modified Bessel function of the first kind, order 0, element by element."""
    values = np.asarray(x, dtype=np.float64)
    return np.array([_i0(v) for v in values.ravel().tolist()]).reshape(values.shape)
