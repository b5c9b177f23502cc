"""The scene: a validated ``config.Scene`` resolved into every number a run needs, and refused if it cannot run.

``resolve(config_scene)`` returns a frozen ``ResolvedScene`` (``resolved``): masses, damping
(``contact``), contact times, dt and the stability limits (``stability``), the particles' sizes
and counts (``sizes``); ``describe`` puts it in words for ``drumsweep check``.  A scene that
cannot run raises ``SceneError`` naming the key and the limit.
"""
from .contact import (
                      contact_time,
                      damping_rate,
                      default_tangential_damping,
                      hertz_contact,
                      hertz_damping_factor,
                      hertz_impact,
                      normal_damping,
                      rolling_constants,
)
from .describe import describe
from .resolve import MAX_STEPS, resolve
from .resolved import CELL_LIST_MIN_COUNT, LAW_FIELDS, MODEL_VERSION, SCENE_GROUPS, ResolvedScene, SceneError
from .sizes import (
                      BED_PACKING_FRACTION,
                      bed_count,
                      hexagonal_site_count,
                      hexagonal_sites,
                      particle_mass_inertia,
                      placement_capacity,
                      size_bounds,
                      size_factors,
                      size_mean_square,
)
from .stability import (
                      ContactModes,
                      assumed_neighbours,
                      contact_assumption,
                      contact_modes,
                      mode_limit,
                      ring_sine,
                      ring_spin_rate,
                      rolling_modes,
                      stability_limit,
                      step_matrix,
)

__all__ = [
    "BED_PACKING_FRACTION", "CELL_LIST_MIN_COUNT", "LAW_FIELDS", "MAX_STEPS", "MODEL_VERSION", "SCENE_GROUPS",
    "ContactModes", "ResolvedScene", "SceneError", "assumed_neighbours", "bed_count", "contact_assumption",
    "contact_modes", "contact_time", "damping_rate", "default_tangential_damping", "describe", "hertz_contact",
    "hertz_damping_factor", "hertz_impact", "hexagonal_site_count", "hexagonal_sites", "mode_limit", "normal_damping",
    "particle_mass_inertia", "placement_capacity", "resolve", "ring_sine", "ring_spin_rate", "rolling_constants",
    "rolling_modes", "size_bounds", "size_factors", "size_mean_square", "stability_limit", "step_matrix",
]
