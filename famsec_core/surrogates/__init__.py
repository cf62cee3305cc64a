"""Shared machinery of the surrogate plugins: validation, scaling, domain, file format.

A surrogate M*(T) learns the trusted solver's reward (mean, std) from named inputs (task
features plus any varied solver parameters). Everything that does not depend on the
learning method lives here, once, one module per concept:

- :mod:`~famsec_core.surrogates.training_data` -- :func:`validate_training_data`: NaN/inf
  features or targets, wrong feature count or names, too few training tasks, constant
  targets, negative std targets: one clear :class:`~famsec_core.errors.EvidenceError`
  before any fitting starts; :func:`check_feature_names` for queries and files;
- :mod:`~famsec_core.surrogates.inputs` -- :class:`SurrogateInputs`, how a (task, trusted
  solver) pair becomes the named input vector (stored with data and model);
- :mod:`~famsec_core.surrogates.scaling` -- :class:`Standardizer`, per-column
  ``(x - loc) / scale`` for inputs and targets;
- :mod:`~famsec_core.surrogates.domain` -- :class:`FeatureDomain`, per-feature training
  ranges with a relative tolerance;
- :mod:`~famsec_core.surrogates.metadata` -- :class:`SurrogateMetadata`: feature names and
  ranges, r_L and r_H, the trusted solver's configuration, how inputs are computed,
  package versions;
- :mod:`~famsec_core.surrogates.model_file` -- :func:`write_model_file`,
  :func:`read_model_file`: one JSON document, no pickle, with a format version and a
  sha256 over its content;
- :mod:`~famsec_core.surrogates.template` -- :class:`SurrogateTemplate`, the abstract
  template the plugins subclass (everything but the learning method);
- :mod:`~famsec_core.surrogates.loader` -- :func:`load_surrogate`, any model file by the
  surrogate name it stores;
- :mod:`~famsec_core.surrogates.ensembles` -- :func:`ensemble_members`, the seeded
  bootstrap resamples of ensemble surrogates;
- :mod:`~famsec_core.surrogates.threads` -- :func:`single_threaded`, one BLAS thread while
  fitting and predicting; :mod:`~famsec_core.surrogates.fit_notes` keeps the fitting
  library's warnings.
"""

from __future__ import annotations

from .domain import FeatureDomain
from .ensembles import ensemble_members, member_seed
from .inputs import SurrogateInputs
from .loader import load_surrogate
from .metadata import SurrogateMetadata, package_versions
from .model_file import FORMAT, FORMAT_VERSION, ModelFile, read_model_file, write_model_file
from .scaling import Standardizer
from .template import COMMON_PARAMS, SurrogateTemplate
from .threads import single_threaded
from .training_data import TrainingData, check_feature_names, validate_training_data

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "COMMON_PARAMS",
    "TrainingData",
    "validate_training_data",
    "check_feature_names",
    "SurrogateInputs",
    "Standardizer",
    "FeatureDomain",
    "SurrogateMetadata",
    "ModelFile",
    "package_versions",
    "write_model_file",
    "read_model_file",
    "SurrogateTemplate",
    "load_surrogate",
    "ensemble_members",
    "member_seed",
    "single_threaded",
]
