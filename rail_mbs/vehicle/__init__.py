"""Vehicle definitions: the file schema (definition), the equipment units, the one element
list both engines use (elements) and the vocabulary of outputs, points and bands (outputs).

Every public name of these modules is importable from here; a module is imported on first use
of one of its names (importing the package costs nothing).
"""

from __future__ import annotations

from ..lazy import lazy_exports

#: Public name -> the module of this package that defines it.
_HOME = {
    # checks
    "available_models": "checks",
    "resolve_model_path": "checks",
    "PLAUSIBLE_FIRST_BENDING_HZ": "checks",
    "check_first_bending": "checks",
    "check_overrides": "checks",
    # definition
    "GRAVITY": "definition",
    "MAX_BENDING_MODES": "definition",
    "DEFAULT_BENDING_DAMPING_RATIO": "definition",
    "SCHEMA": "definition",
    "Vehicle": "definition",
    "CarBody": "definition",
    "Bogie": "definition",
    "Suspension": "definition",
    "Absorber": "definition",
    "MountHardware": "definition",
    "Wheelset": "definition",
    "DEFAULT_WHEELSET_MASS": "definition",
    "DEFAULT_WHEEL_RADIUS": "definition",
    "hertz_coefficient": "definition",
    "PLAUSIBLE_RANGES": "definition",
    # elements
    "Body": "elements",
    "BeamBending": "elements",
    "Attachment": "elements",
    "SpringDamper": "elements",
    "bodies": "elements",
    "force_elements": "elements",
    "dof_names": "elements",
    "dof_slices": "elements",
    "point_gradient": "elements",
    "free_free_beta_l": "elements",
    "BODY_NAMES": "elements",
    "BENDING_ORDINALS": "elements",
    # equipment
    "EquipmentUnit": "equipment",
    "EQUIPMENT_SCHEMA": "equipment",
    "EQUIPMENT_RANGES": "equipment",
    "EQUIPMENT_REQUIRED": "equipment",
    "ISOLATOR_KINDS": "equipment",
    "UNIT_NAME_PATTERN": "equipment",
    "RESERVED_UNIT_NAMES": "equipment",
    "check_value": "equipment",
    "range_message": "equipment",
    "check_equipment_list": "equipment",
    "support_overlaps": "equipment",
    "unit_from_table": "equipment",
    "support_extent_m": "equipment",
    "DEFAULT_MOUNTS": "equipment",
    "DEFAULT_WORKING_RANGE": "equipment",
    "EXCITATION_RANGE_HZ": "equipment",
    "check_unit_source": "equipment",
    "UNIT_ISOLATOR_KINDS": "equipment",
    # outputs
    "OUTPUTS": "outputs",
    "OUTPUT_UNITS": "outputs",
    "OUTPUT_TITLES": "outputs",
    "POINTS": "outputs",
    "POINT_TITLES": "outputs",
    "POINT_SIDES": "outputs",
    "BANDS_HZ": "outputs",
    "RIGID_BAND_HZ": "outputs",
    "band_label": "outputs",
    "band_suffix": "outputs",
    "floor_point_name": "outputs",
    "output_unit": "outputs",
}

__all__ = sorted(_HOME)

__getattr__, __dir__ = lazy_exports(__name__, _HOME)
