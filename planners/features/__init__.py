"""Model inputs built from :class:`~surround_aug.datatypes.Sample` objects (PLUTO-like features)."""

from planners.features.pluto import PlutoFeaturizer, SkipInvalid, ego_centred
from planners.features.types import (
    ContrastiveFeatures,
    NoReferenceLineError,
    PlutoFeatureConfig,
    PlutoFeatures,
)

__all__ = [
    "ContrastiveFeatures",
    "NoReferenceLineError",
    "PlutoFeatureConfig",
    "PlutoFeaturizer",
    "PlutoFeatures",
    "SkipInvalid",
    "ego_centred",
]
