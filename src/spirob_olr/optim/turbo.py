"""TuRBO-1 refiner: trust-region Bayesian optimization (Eriksson et al. 2019) with BoTorch and GPyTorch.

One trust region (TR), a hyper-rectangle in the unit box, is centred on the
best point of the current run; a GP (BoTorch ``SingleTaskGP``, Matern-5/2
ARD kernel, outputs standardized, fitted by ``fit_gpytorch_mll``) models the
cost inside it, and each iteration picks ``popsize`` candidates by Thompson
sampling on a Sobol perturbation set inside the TR (each candidate perturbs
a random subset of about 20 coordinates of the centre, TuRBO's mask for
d > 20). ``success_tolerance`` improving batches in a row double the side
length (up to ``length_max``), ``failure_tolerance`` non-improving ones halve
it; below ``length_min`` the run restarts.

As a *refiner* it differs from TuRBO's global setting in three documented
ways: the first TR is centred on x0 (evaluated first, evaluation 1) with side
``length0 = 2 * scale``, i.e. x0 +- scale per coordinate before the
lengthscale weighting (the same +- scale that Nelder-Mead's simplex and
SPSA's perturbation use); the initial design is ``popsize`` Sobol points in
that TR instead of a design over the whole box; and a restart goes back to x0
(like CMA-ES's restarts), keeping x0's known cost as the new run's first
data point without re-evaluating it.

The GP is trained on at most ``max_train`` points of the current run, those
nearest to the TR centre (a local model is what TuRBO needs; the exact
Cholesky solve is cubic in the training set). Overhead per iteration (GP fit
+ Thompson sampling, everything but the rollouts), measured through
``refine("turbo", ...)`` on a free 24-D cost, popsize 16, 2400 candidates,
2 CPU cores shared with other jobs (load average about 5): 1.0 s with under
64 training points, 1.3-1.5 s with 128-256 (the fit is about 0.6-1.3 s of
it at 256 points, sampling about 0.7 s). A batch of 16 rollouts costs about
0.6 s on the real problem, so TuRBO roughly triples CMA-ES's wall time per
rollout.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from ..problem import Problem
from .base import BudgetedObjective, BudgetExhausted, RefineResult

# torch, GPyTorch and BoTorch are imported inside the functions: importing spirob_olr.optim (every stage and the
# CLI do) stays about a second faster for the runs that never use TuRBO.

__all__ = ["TrustRegion", "fit_gp", "refine_turbo", "thompson_candidates"]

TORCH_THREADS = 1
"""torch intra-op threads while TuRBO runs (restored after). Its matrices are small (<= 256 training points,
2400 candidates), and torch's worker threads spin-wait: on 2 cores shared with rollouts or other processes a
128-point GP fit took 18.5 s with 2 threads and 1.06 s with 1."""
IMPROVEMENT_RTOL = 1e-3
"""A batch improves when its best cost beats the run's best by this fraction of |best| (TuRBO's rule)."""


@dataclass
class TrustRegion:
    """TuRBO-1's trust-region state (side length in unit-box coordinates and the two counters).

    ``update(batch_costs)`` counts a batch as a success when it improves on
    the run's best by IMPROVEMENT_RTOL * |best|, doubles the length after
    ``success_tolerance`` successes in a row, halves it after
    ``failure_tolerance`` failures in a row, and returns True when the
    length fell below ``length_min`` (restart).
    """

    length: float
    best_cost: float
    success_tolerance: int
    failure_tolerance: int
    length_min: float
    length_max: float
    successes: int = 0
    failures: int = 0

    def update(self, batch_costs: np.ndarray) -> bool:
        batch_best = float(np.min(batch_costs))
        if batch_best < self.best_cost - IMPROVEMENT_RTOL * abs(self.best_cost):
            self.successes, self.failures = self.successes + 1, 0
        else:
            self.successes, self.failures = 0, self.failures + 1
        if self.successes == self.success_tolerance:
            self.length, self.successes = min(2.0 * self.length, self.length_max), 0
        elif self.failures == self.failure_tolerance:
            self.length, self.failures = self.length / 2.0, 0
        self.best_cost = min(self.best_cost, batch_best)
        return self.length < self.length_min


def fit_gp(z: np.ndarray, costs: np.ndarray):
    """BoTorch SingleTaskGP of -cost (BoTorch maximizes) on unit-box points z (n, d), costs (n,).

    Matern-5/2 ARD kernel with the constraints of TuRBO's reference code
    (lengthscale in [0.005, 2], outputscale in [0.05, 20], noise in
    [5e-4, 0.2] of the standardized variance: the costs are deterministic
    but nonsmooth, and a little noise keeps the fit from interpolating kinks).
    Outputs are standardized by ``Standardize``; float64; exact Cholesky.
    Non-finite costs are replaced by the worst finite one (the GP cannot take
    them; the refiner's record keeps the originals).
    """
    import gpytorch
    import torch
    from botorch.exceptions import ModelFittingError
    from botorch.fit import fit_gpytorch_mll
    from botorch.models import SingleTaskGP
    from botorch.models.transforms.outcome import Standardize
    from gpytorch.constraints import Interval
    from gpytorch.kernels import MaternKernel, ScaleKernel
    from gpytorch.likelihoods import GaussianLikelihood
    from gpytorch.mlls import ExactMarginalLogLikelihood

    costs = np.asarray(costs, dtype=float)
    finite = np.isfinite(costs)
    if not finite.any():
        raise ValueError("TuRBO needs at least one finite cost to fit its GP, got none")
    costs = np.where(finite, costs, costs[finite].max())
    dim = z.shape[1]
    covar = ScaleKernel(MaternKernel(nu=2.5, ard_num_dims=dim, lengthscale_constraint=Interval(0.005, 2.0)),
                        outputscale_constraint=Interval(0.05, 20.0))
    likelihood = GaussianLikelihood(noise_constraint=Interval(5e-4, 0.2))
    model = SingleTaskGP(torch.as_tensor(z, dtype=torch.float64),
                         torch.as_tensor(-costs[:, None], dtype=torch.float64),
                         likelihood=likelihood, covar_module=covar, outcome_transform=Standardize(m=1))
    with gpytorch.settings.max_cholesky_size(float("inf")):
        try:
            fit_gpytorch_mll(ExactMarginalLogLikelihood(model.likelihood, model))
        except ModelFittingError:
            pass  # keep the initial hyperparameters: a crude model still orders the candidates
    return model


def thompson_candidates(model, center: np.ndarray, length: float, count: int, n_candidates: int,
                        sobol) -> np.ndarray:
    """``count`` distinct unit-box points (count, d) chosen by Thompson sampling inside the trust region.

    The TR is ``center`` (d,) +- length / 2 * w, clipped to the box, with
    w the GP lengthscales rescaled to geometric mean 1 (longer side along
    dimensions the cost varies slowly in). The candidate set is
    ``n_candidates`` Sobol points of the TR in which each coordinate is
    perturbed with probability min(20 / d, 1) and kept at the centre
    otherwise (at least one perturbed), as in TuRBO; one joint posterior
    sample per chosen point picks its maximizer of -cost, without replacement.
    Random draws use torch's global generator (seeded by the caller).
    """
    import gpytorch
    import torch
    from botorch.generation.sampling import MaxPosteriorSampling

    dim = center.size
    x_center = torch.as_tensor(center, dtype=torch.float64)
    weights = model.covar_module.base_kernel.lengthscale.detach().reshape(-1).to(torch.float64)
    weights = weights / weights.mean()
    weights = weights / torch.prod(weights.pow(1.0 / dim))
    lower = torch.clamp(x_center - weights * length / 2.0, 0.0, 1.0)
    upper = torch.clamp(x_center + weights * length / 2.0, 0.0, 1.0)
    pert = lower + (upper - lower) * sobol.draw(n_candidates).to(torch.float64)
    mask = torch.rand(n_candidates, dim, dtype=torch.float64) <= min(20.0 / dim, 1.0)
    empty = torch.where(mask.sum(dim=1) == 0)[0]
    mask[empty, torch.randint(0, dim, size=(len(empty),))] = True
    cand = x_center.expand(n_candidates, dim).clone()
    cand[mask] = pert[mask]
    with torch.no_grad(), gpytorch.settings.max_cholesky_size(float("inf")):
        chosen = MaxPosteriorSampling(model=model, replacement=False)(cand, num_samples=count)
    return chosen.numpy()


def _nearest(z: np.ndarray, costs: np.ndarray, center: np.ndarray, cap: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``cap`` points of z (n, d) nearest to ``center`` (all of them when n <= cap), with their costs."""
    if len(z) <= cap:
        return z, costs
    keep = np.argsort(np.linalg.norm(z - center, axis=1), kind="stable")[:cap]
    return z[keep], costs[keep]


def _check_settings(scale: float, popsize: int, n_candidates: int | None, max_train: int,
                    success_tolerance: int, failure_tolerance: int | None, length_min: float,
                    length_max: float) -> None:
    if not 0 < scale <= 1:
        raise ValueError(f"optimizer scale must lie in (0, 1] (unit-box coordinates), got {scale}")
    for name, value, least in (("popsize", popsize, 1), ("max_train", max_train, 2),
                               ("success_tolerance", success_tolerance, 1)):
        if int(value) != value or value < least:
            raise ValueError(f"TuRBO {name} must be an integer >= {least}, got {value!r}")
    for name, value in (("n_candidates", n_candidates), ("failure_tolerance", failure_tolerance)):
        if value is not None and (int(value) != value or value < 1):
            raise ValueError(f"TuRBO {name} must be a positive integer or None, got {value!r}")
    if n_candidates is not None and n_candidates < popsize:
        raise ValueError(f"TuRBO n_candidates ({n_candidates}) must be at least popsize ({popsize})")
    if not 0 < length_min < length_max:
        raise ValueError(f"TuRBO needs 0 < length_min < length_max, got {length_min} and {length_max}")


def refine_turbo(problem: Problem, x0: np.ndarray, budget: int, seed: int, scale: float = 0.2, popsize: int = 16,
                 stop_on_success: bool = False, desc: str = "TuRBO-1", judge_every: bool = True,
                 n_candidates: int | None = None, max_train: int = 256, success_tolerance: int = 3,
                 failure_tolerance: int | None = None, length_min: float = 0.5**7,
                 length_max: float = 1.6) -> RefineResult:
    """Minimize the problem's cost from ``x0`` (raw p, (d,)) with TuRBO-1 within ``budget`` rollouts.

    Args:
        scale: initial step in unit-box coordinates; the first TR side is
            ``min(2 * scale, length_max)`` (x0 +- scale per coordinate).
        popsize: TuRBO's batch size, one batched rollout per iteration (the
            CMA-ES population by default); also the initial design size.
        n_candidates: Thompson-sampling candidate set size, default
            ``min(100 d, 5000)`` as in TuRBO's reference code.
        max_train: GP training points kept (nearest to the TR centre).
        success_tolerance, failure_tolerance: TuRBO's counters, default 3
            and ``ceil(max(4, d) / popsize)`` (the paper's values).
        length_min, length_max: restart threshold and cap of the TR side
            (TuRBO's 0.5^7 and 1.6).

    x0 is evaluation 1 and the budget is exact (:class:`BudgetedObjective`);
    ``stop_on_success`` stops at the first success, ``judge_every=False``
    judges only the start and the final best. Deterministic for a seed:
    torch's generator is seeded inside ``torch.random.fork_rng`` (the
    caller's torch RNG state is left as it was) and each run's Sobol engine
    is seeded from ``seed`` and the restart index.
    """
    import torch
    from torch.quasirandom import SobolEngine

    _check_settings(scale, popsize, n_candidates, max_train, success_tolerance, failure_tolerance, length_min,
                    length_max)
    objective = BudgetedObjective(problem, budget, stop_on_success, desc, judge_every)
    z0 = objective.to_unit(np.asarray(x0, dtype=float))
    dim = z0.size
    n_cand = int(n_candidates) if n_candidates is not None else min(100 * dim, 5000)
    fail_tol = int(failure_tolerance) if failure_tolerance is not None else math.ceil(max(4, dim) / popsize)
    length0 = min(2.0 * scale, length_max)
    generations: list[dict] = []
    threads = torch.get_num_threads()
    torch.set_num_threads(TORCH_THREADS)
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(int(seed))
        try:
            cost0 = objective(z0[None])
            for restart in itertools.count():
                sobol = SobolEngine(dim, scramble=True, seed=int(seed) + 7919 * restart)
                # initial design: Sobol points of the first TR (unweighted: no GP yet)
                init = np.clip(z0 + length0 * (sobol.draw(popsize).to(torch.float64).numpy() - 0.5), 0.0, 1.0)
                z_run = np.vstack([z0[None], init])
                c_run = np.concatenate([cost0, objective(init)])
                region = TrustRegion(length0, float(np.min(c_run)), int(success_tolerance), fail_tol,
                                     float(length_min), float(length_max))
                restarting = False
                while not restarting:
                    center = z_run[int(np.argmin(c_run))]
                    model = fit_gp(*_nearest(z_run, c_run, center, int(max_train)))
                    z_next = thompson_candidates(model, center, region.length, min(popsize, objective.remaining),
                                                 n_cand, sobol)
                    c_next = objective(z_next)
                    z_run, c_run = np.vstack([z_run, z_next]), np.concatenate([c_run, c_next])
                    restarting = region.update(c_next)
                    generations.append({"evaluations": objective.evaluations, "best_cost": objective.best_cost,
                                        "generation_best": float(c_next.min()), "length": region.length,
                                        "restart": restart, "train_points": min(len(z_run) - len(z_next),
                                                                                int(max_train))})
        except BudgetExhausted:
            pass
        finally:
            torch.set_num_threads(threads)
    return objective.result(generations)
