r"""Physics checks of a robot description before it is used.

Neither Pinocchio nor yourdfpy checks the physics of a URDF: Pinocchio
accepts a negative mass (its mass matrix then reaches about -1e77), an
inertia that breaks the triangle inequality, a zero joint axis or a moving
link without ``<inertial>`` (a singular :math:`M(q)`, NaN from ABA), and
silently drops an ``<inertial>`` whose mass is not a number. The checks
here run on the XML (:func:`check_urdf`) and on the Pinocchio model
(:func:`check_model`); each failure names the link or joint, the rule and
the value received. Mesh files must stay inside the trees the URDF was
given (:func:`check_mesh_paths`). The rules and their tolerances are listed in
``docs/robots.md``.
"""

from ._rules import (
    AXIS_NORM_TOL,
    INERTIA_REL_TOL,
    JOINT_TYPES,
    MASS_MATRIX_REL_TOL,
    MAX_ARMATURE,
    MAX_DAMPING,
    N_MASS_MATRIX_SAMPLES,
    inertia_violation,
)
from .fidelity import FIDELITY_REL_TOL, check_inertias_match
from .meshes import check_geometry_paths, check_mesh_paths
from .model import check_model, refuse_floating_base
from .unread import transmission_joints, unread_physics
from .urdf import check_urdf, parse_urdf_xml

__all__ = [
    "AXIS_NORM_TOL",
    "FIDELITY_REL_TOL",
    "INERTIA_REL_TOL",
    "JOINT_TYPES",
    "MASS_MATRIX_REL_TOL",
    "MAX_ARMATURE",
    "MAX_DAMPING",
    "N_MASS_MATRIX_SAMPLES",
    "check_geometry_paths",
    "check_inertias_match",
    "check_mesh_paths",
    "check_model",
    "check_urdf",
    "inertia_violation",
    "parse_urdf_xml",
    "refuse_floating_base",
    "transmission_joints",
    "unread_physics",
]
