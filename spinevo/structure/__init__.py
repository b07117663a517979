"""Beam finite elements, frame assembly, modal analysis and the seed paper's satellite models.

Public API::

    Material, Section, SEED_MATERIAL, SEED_SECTION      (material.py)
    beam_element_matrices, element_rotation             (beam.py)
    Frame                                               (frame.py)
    modal_analysis, ModalResult                         (modal.py)
    seed_model, SeedModel, SEED_MODEL_NAMES             (seed_models.py)
"""

from spinevo.structure.beam import beam_element_matrices, element_rotation
from spinevo.structure.frame import Frame
from spinevo.structure.material import SEED_MATERIAL, SEED_SECTION, Material, Section
from spinevo.structure.modal import ModalResult, count_rigid_body_modes, modal_analysis
from spinevo.structure.seed_models import SEED_MODEL_NAMES, SeedModel, seed_model

__all__ = [
    "Material",
    "Section",
    "SEED_MATERIAL",
    "SEED_SECTION",
    "beam_element_matrices",
    "element_rotation",
    "Frame",
    "modal_analysis",
    "ModalResult",
    "count_rigid_body_modes",
    "seed_model",
    "SeedModel",
    "SEED_MODEL_NAMES",
]
