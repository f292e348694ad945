"""Optimization of isolator parameters and locations (thesis §2.6, Table 2.1; SPEC §5).

scipy.optimize only, no Qt. :class:`OptimizationProblem` turns a project's
``optimization:`` section into design variables; :class:`Evaluator` scores a whole
population with one batched :class:`~isolab.core.analysis.MountModel`; :func:`optimize`
runs differential evolution and an SLSQP polish with the limits as constraints.
"""

from .objective import Evaluation, Evaluator
from .problem import SCENARIOS, LocationSpace, OptimizationProblem, Variable
from .result import BestSoFar, OptimizationResult, apply_design, limit_status
from .solver import SolverSettings, objective_of, optimize, optimize_project

__all__ = [
    "BestSoFar", "Evaluation", "Evaluator", "LocationSpace", "OptimizationProblem", "OptimizationResult", "SCENARIOS",
    "SolverSettings", "Variable", "apply_design", "limit_status", "objective_of", "optimize", "optimize_project",
]
