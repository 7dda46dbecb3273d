"""The white paper's equations as pure functions that broadcast over numpy arrays.

Each function evaluates one quantity, takes SI units and radians, and names its
white-paper equation in its docstring.  Plain Python scalars in give Python floats
out (evaluated with :mod:`math`, which is much faster than numpy for one value);
anything array-like gives numpy arrays of the broadcast shape.
"""

from .bearing import (
    bearing_capacity_factor_c,
    bearing_capacity_factor_gamma,
    bearing_capacity_factor_q,
    cohesive_deformation_modulus,
    density_deformation_modulus,
    safe_load,
)
from .bekker import (
    angle_of_attack,
    bulldozing_resistance,
    compression_resistance,
    compression_resistance_from_load,
    contact_area,
    contact_length,
    gravitational_resistance,
    pressure,
    rolling_resistance,
    rupture_length,
    sinkage,
)
from .traction import (
    grouser_ideal_tractive_force,
    grouser_tractive_force,
    grousers_in_contact,
    ideal_tractive_force,
    shear_displacement_factor,
    shear_strength,
    slip_ratio,
    smooth_tractive_force,
)

__all__ = [
    "angle_of_attack",
    "bearing_capacity_factor_c",
    "bearing_capacity_factor_gamma",
    "bearing_capacity_factor_q",
    "bulldozing_resistance",
    "cohesive_deformation_modulus",
    "compression_resistance",
    "compression_resistance_from_load",
    "contact_area",
    "contact_length",
    "density_deformation_modulus",
    "gravitational_resistance",
    "grouser_ideal_tractive_force",
    "grouser_tractive_force",
    "grousers_in_contact",
    "ideal_tractive_force",
    "pressure",
    "rolling_resistance",
    "rupture_length",
    "safe_load",
    "shear_displacement_factor",
    "shear_strength",
    "sinkage",
    "slip_ratio",
    "smooth_tractive_force",
]
