"""The physics core: numpy + scipy only, SI units, no Qt, no YAML, no plotting."""

from .analysis import AnalysisResult, MountModel, analyze, random_grid, response_points
from .assembly import SystemMatrices, assemble, isolator_global_stiffness, point_transfer, rotation_matrix
from .errors import Cancelled, IsolabError, IsolabWarning, ModelError, UnstableLayoutError
from .excitation import AXES, HarmonicExcitation, RandomExcitation, Tone, axes_mask
from .frequency_response import ModalReceptance, direct_transmissibility
from .cancel import CancelToken, check_cancel, report_progress
from .limits import LIMIT_NAMES, LIMIT_SPECS, LIMITS, LimitCheck, LimitSpec, Limits, evaluate_limits, psd_envelope_excess
from .grid import log_grid, resolving_grid
from .harmonic import HarmonicResult, harmonic_response
from .modal import DOF_NAMES, ModalResult, modal_analysis
from .model import STANDARD_GRAVITY, Isolator, MountArrays, MountSystem, PointOfInterest, RigidBody
from .psd import AccelerationPsd, loglog_integrate, loglog_segment_integral
from .random_response import RandomResult, isolation_performance_pct, random_response
from .static import StaticResult, static_deflection
# real isolators (SPEC §8): types, their batched tables, the direct solve, self-consistent modes, ratings
from .direct_response import DirectReceptance
from .dynamic_modal import DynamicModalResult, modal_loss_factors, self_consistent_modal
from .frequency_dependence import FrequencyDependence
from .isolator_types import IsolatorType, Rating
from .ratings import RatingQuantities, rating_quantities

__all__ = [
    "CancelToken", "check_cancel", "report_progress", "LIMIT_NAMES", "LIMIT_SPECS", "LIMITS", "LimitCheck", "LimitSpec", "Limits",
    "evaluate_limits", "psd_envelope_excess",
    "AXES", "AccelerationPsd", "AnalysisResult", "Cancelled", "DOF_NAMES", "HarmonicExcitation",
    "HarmonicResult", "IsolabError", "IsolabWarning", "Isolator", "ModalReceptance", "ModalResult", "ModelError",
    "MountArrays", "MountModel", "MountSystem", "PointOfInterest", "RandomExcitation", "RandomResult",
    "RigidBody", "STANDARD_GRAVITY", "StaticResult", "SystemMatrices", "Tone", "UnstableLayoutError",
    "analyze", "assemble", "axes_mask", "direct_transmissibility", "harmonic_response",
    "isolation_performance_pct", "isolator_global_stiffness", "log_grid", "loglog_integrate",
    "loglog_segment_integral", "modal_analysis", "point_transfer", "random_grid", "random_response",
    "resolving_grid", "response_points", "rotation_matrix", "static_deflection",
    "DirectReceptance", "DynamicModalResult", "FrequencyDependence", "IsolatorType", "Rating", "RatingQuantities",
    "modal_loss_factors", "rating_quantities", "self_consistent_modal",
]
