"""One Gaussian-process regression, by scikit-learn (the library choice: docs/search.md).

Kernel: a constant times an anisotropic Matérn 5/2 (one length scale per coordinate, the usual
choice for engineering responses that are smooth but not analytic; Rasmussen & Williams 2006,
§4.2), a linear trend, and a small white-noise term, which CFD's iteration-to-iteration
scatter justifies (0.002–0.009 % rms, docs/search.md) and which keeps the factorisation well
conditioned.
Hyperparameters by maximum marginal likelihood with a few seeded restarts, so a fit is a
deterministic function of its data.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import (
    ConstantKernel,
    DotProduct,
    Kernel,
    Matern,
    WhiteKernel,
)

from shared.genocop.polytope import FloatArray

# A length scale or noise level at its bound is information (a flat coordinate, data without
# noise), not a fault. Filtered once for the GP module's warnings rather than around each fit:
# catch_warnings swaps the process's filter list, which races when a campaign's studies fit
# their models in threads side by side (the warnings leaked into `hullopt campaign run`).
warnings.filterwarnings(
    "ignore", category=ConvergenceWarning, module=r"sklearn\.gaussian_process"
)

#: Length scales in unit coordinates: below 0.1 a 5-D model with tens of points explains one
#: hull by a spike of its own; above 30 a coordinate is flat, and larger only slows the fit.
LENGTH_SCALE_BOUNDS = (0.1, 30.0)
#: White noise relative to the (normalised) output variance.
NOISE_BOUNDS = (1e-9, 1e-2)
RESTARTS = 3


def _kernel(bounds: Sequence[tuple[float, float]], linear: bool) -> Kernel:
    kernel = ConstantKernel(1.0, (1e-3, 1e3)) * Matern(
        length_scale=np.ones(len(bounds)), length_scale_bounds=list(bounds), nu=2.5
    ) + WhiteKernel(1e-6, NOISE_BOUNDS)
    if linear:
        # A linear trend under the Matérn part (Bayesian linear regression as a kernel): drag
        # moves nearly linearly across much of the box, and without it a model far from its
        # points reverts to the mean instead of continuing the slope (docs/search.md).
        kernel = kernel + ConstantKernel(0.1, (1e-4, 1e2)) * DotProduct(1.0, (1e-3, 1e2))
    return kernel


@dataclass(frozen=True, eq=False)
class GaussianProcess:
    regressor: GaussianProcessRegressor
    inputs: FloatArray  #: the training coordinates
    outputs: FloatArray  #: the training values, in the caller's units

    @classmethod
    def fit(
        cls,
        u: FloatArray,
        y: FloatArray,
        seed: int,
        length_scale_bounds: Sequence[tuple[float, float]] | None = None,
        linear: bool = True,
    ) -> GaussianProcess:
        """Fitted on (u, y) with its hyperparameters optimised (length scales within the
        bounds given per coordinate, by default LENGTH_SCALE_BOUNDS for all; a linear trend
        kernel added when `linear`)."""
        bounds = length_scale_bounds or [LENGTH_SCALE_BOUNDS] * u.shape[1]
        gp = GaussianProcessRegressor(
            _kernel(bounds, linear),
            normalize_y=True,
            n_restarts_optimizer=RESTARTS,
            random_state=seed,
        )
        gp.fit(u, y)
        return cls(gp, u.copy(), y.copy())

    def conditioned(self, u: FloatArray, y: FloatArray) -> GaussianProcess:
        """The same hyperparameters on other data (kriging believer: real points + fantasies)."""
        gp = GaussianProcessRegressor(self.regressor.kernel_, normalize_y=True, optimizer=None)
        gp.fit(u, y)
        return GaussianProcess(gp, u.copy(), y.copy())

    def predict(self, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        mean, std = self.regressor.predict(np.atleast_2d(u), return_std=True)
        return np.asarray(mean, dtype=np.float64), np.asarray(std, dtype=np.float64)

    def describe(self) -> str:
        return str(self.regressor.kernel_)
