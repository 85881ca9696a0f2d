"""Track structures under the wheels of a run with wheelset bodies (docs/theory.md §11).

A track structure is a TOML file (``models/tracks/<name>.toml``, or any path) with ``[meta]``
(``name``, ``source``) and ``[structure]``: ``kind = "lumped"`` and ``mass``, ``stiffness``,
``damping`` per wheel (kg, N/m, N s/m): under each wheel an effective track mass M_t on a
spring K_t and damper C_t to ground, moving with the wheel; the planar wheelset stands on
two rails, so per wheelset the track is 2 M_t, 2 K_t, 2 C_t. ``rigid`` (no file) is the rail
fixed to ground. A file may add ``[derivation]``: the discrete-support parameters its lumped
values were derived from by :func:`lumped_from_discrete_support`; the lumped values must then
equal the recipe's (to 1e-3).

Files are validated like vehicle files: unknown sections and keys, missing keys, values of the
wrong kind and values outside a plausible range are all named at once.
"""

from __future__ import annotations

import hashlib
import math
import os
from dataclasses import dataclass
from pathlib import Path

from ..data import data_dir, load_toml
from ..errors import InputError, closest

__all__ = ["TrackStructure", "load_track_structure", "available_track_structures",
           "lumped_from_discrete_support", "RIGID", "TRACK_KINDS", "PLAUSIBLE_TRACK_RANGES",
           "DERIVATION_KEYS", "p2_formula"]

#: The name of the rigid track (the rail fixed to ground; no file).
RIGID = "rigid"
#: Kinds of track structure a file may describe.
TRACK_KINDS = ("lumped",)
#: [structure] key -> (low, high) per wheel in SI: outside is a unit mistake, not a track.
#: Quoted effective track masses are ~100-1000 kg per wheel, stiffnesses 20-500 MN/m,
#: dampings 10-200 kN s/m; the ranges are an order of magnitude or more wider (a very stiff
#: track stands for the rigid limit).
PLAUSIBLE_TRACK_RANGES = {"mass": (1.0, 1.0e4), "stiffness": (1.0e6, 1.0e12),
                          "damping": (0.0, 1.0e7)}
_STRUCTURE_UNITS = {"kind": "", "mass": "kg", "stiffness": "N/m", "damping": "N s/m"}
#: [derivation] keys (SI, per rail seat): what :func:`lumped_from_discrete_support` takes.
DERIVATION_KEYS = {
    "rail_youngs_modulus": "Pa", "rail_second_moment": "m^4", "rail_mass_per_length": "kg/m",
    "sleeper_spacing": "m", "pad_stiffness": "N/m", "pad_damping": "N s/m",
    "sleeper_mass": "kg", "ballast_mass": "kg", "ballast_stiffness": "N/m",
    "ballast_damping": "N s/m", "subgrade_stiffness": "N/m", "subgrade_damping": "N s/m",
}
_SECTIONS = {"meta": ("name", "source", "description"), "structure": tuple(_STRUCTURE_UNITS),
             "derivation": tuple(DERIVATION_KEYS)}


@dataclass(frozen=True)
class TrackStructure:
    """A track under the wheels: ``rigid`` or a lumped mass-spring-damper per wheel.

    Attributes
    ----------
    name : str
        ``"rigid"``, or the file's ``meta.name``.
    kind : str
        ``"rigid"`` or ``"lumped"``.
    mass, stiffness, damping : float
        M_t (kg), K_t (N/m), C_t (N s/m) per wheel (0 for the rigid track).
    source : str
        Where the values come from.
    path : str
        The file read ("" for the rigid track).
    sha256 : str
        SHA-256 of the file's bytes ("" for the rigid track).
    """

    name: str = RIGID
    kind: str = RIGID
    mass: float = 0.0
    stiffness: float = 0.0
    damping: float = 0.0
    source: str = ""
    path: str = ""
    sha256: str = ""

    @property
    def is_rigid(self) -> bool:
        return self.kind == RIGID

    def to_json(self) -> dict:
        """``{name, kind, sha256}`` plus the lumped values (what summary.json records)."""
        out = {"name": self.name, "kind": self.kind, "sha256": self.sha256}
        if not self.is_rigid:
            out.update({"mass_kg": self.mass, "stiffness_n_per_m": self.stiffness,
                        "damping_n_s_per_m": self.damping, "source": self.source,
                        "path": self.path})
        return out

    def natural_frequency_hz(self, unsprung_mass_kg: float) -> float:
        """f_P2 = √(K_t/(M_u + M_t))/2π of the wheel (unsprung mass per wheel M_u) on the
        track with a rigid contact, Hz (inf on the rigid track)."""
        if self.is_rigid:
            return math.inf
        return math.sqrt(self.stiffness / (unsprung_mass_kg + self.mass)) / (2 * math.pi)


def p2_formula(dip_angle_rad: float, speed_m_s: float, unsprung_mass_kg: float,
               track: TrackStructure, static_wheel_load_n: float) -> float:
    """The P2 force of a dip (Jenkins et al. 1974), N per wheel:
    ``P0 + 2α V √(M_u/(M_u+M_t)) [1 − C_t π/(4 √(K_t (M_u+M_t)))] √(K_t M_u)``
    (``dip_angle_rad`` = 2α, the total dip angle; SI per wheel)."""
    m_u, m_t, k_t, c_t = unsprung_mass_kg, track.mass, track.stiffness, track.damping
    bracket = 1.0 - c_t * math.pi / (4.0 * math.sqrt(k_t * (m_u + m_t)))
    return static_wheel_load_n + dip_angle_rad * speed_m_s * math.sqrt(m_u / (m_u + m_t)) \
        * bracket * math.sqrt(k_t * m_u)


def lumped_from_discrete_support(p: dict) -> dict:
    """Per-wheel lumped M_t, K_t, C_t of a rail on discrete supports (the stated recipe).

    ``p``: :data:`DERIVATION_KEYS` (per rail seat). The seat's layers (pad, ballast,
    subgrade) act in series, k_s = 1/(1/k_pad + 1/k_b + 1/k_f), spread over the sleeper
    spacing s as a Winkler foundation k_w = k_s/s under the rail (E I). A wheel load P bends
    the rail into the bowl w(x) = w_0 e^{−β|x|} (cos βx + sin β|x|), β = (k_w/(4EI))^{1/4},
    w_0 = P β/(2 k_w), so the wheel-point static stiffness, rail bending included, is

    * K_t = 2 k_w/β.

    The masses move with the bowl, each layer's mass with its share of the seat deflection
    (sleeper r_s = (1/k_b + 1/k_f)/Σ, ballast r_b = (1/k_f)/Σ, Σ = 1/k_s), and each damper
    sees its own layer's share (pad (1/k_pad)/Σ, ballast (1/k_b)/Σ, subgrade (1/k_f)/Σ);
    kinetic energy and dissipation over the bowl, ∫ (w/w_0)² dx = 3/(2β), give

    * M_t = 3/(2β) [m_rail + (m_sleeper r_s² + m_ballast r_b²)/s],
    * C_t = 3/(2β) Σ_layers c_j r_j² / s.

    Returns ``{"mass", "stiffness", "damping", "beta_per_m", "seat_stiffness"}`` (SI).
    """
    ei = p["rail_youngs_modulus"] * p["rail_second_moment"]
    flex = {"pad": 1.0 / p["pad_stiffness"], "ballast": 1.0 / p["ballast_stiffness"],
            "subgrade": 1.0 / p["subgrade_stiffness"]}
    total = sum(flex.values())
    k_seat = 1.0 / total
    spacing = p["sleeper_spacing"]
    k_w = k_seat / spacing
    beta = (k_w / (4.0 * ei)) ** 0.25
    bowl = 3.0 / (2.0 * beta)
    r_sleeper = (flex["ballast"] + flex["subgrade"]) / total
    r_ballast = flex["subgrade"] / total
    mass = bowl * (p["rail_mass_per_length"] + (p["sleeper_mass"] * r_sleeper ** 2
                                                 + p["ballast_mass"] * r_ballast ** 2) / spacing)
    damping = bowl * (p["pad_damping"] * (flex["pad"] / total) ** 2
                      + p["ballast_damping"] * (flex["ballast"] / total) ** 2
                      + p["subgrade_damping"] * (flex["subgrade"] / total) ** 2) / spacing
    return {"mass": mass, "stiffness": 2.0 * k_w / beta, "damping": damping,
            "beta_per_m": beta, "seat_stiffness": k_seat}


def available_track_structures() -> list[str]:
    """Names of the shipped track structures (``models/tracks/*.toml``) and ``rigid``."""
    folder = data_dir("models") / "tracks"
    return [RIGID] + sorted(p.stem for p in folder.glob("*.toml"))


def load_track_structure(name_or_path) -> TrackStructure:
    """``"rigid"`` (the default track), a shipped name or a TOML path.

    Raises
    ------
    InputError
        Unknown name (with the closest), missing file, or every rule the file breaks, one
        problem after another in one message naming the file and key.
    """
    if isinstance(name_or_path, TrackStructure):
        return name_or_path
    text = os.fspath(name_or_path)
    if text == RIGID:
        return TrackStructure()
    if text.endswith(".toml") or "/" in text or os.sep in text:
        path = Path(text).expanduser()
        if not path.is_file():
            raise InputError(f"track_structure = {text!r}: file not found")
    else:
        path = data_dir("models") / "tracks" / f"{text}.toml"
        if not path.is_file():
            names = available_track_structures()
            raise InputError(f"track_structure = {text!r}: unknown track structure"
                             f"{closest(text, names)}; available: {', '.join(names)} (or a "
                             "path to a .toml file)")
    data = load_toml(path, InputError)
    errors = _validate(data, str(path))
    if errors:
        raise InputError("; ".join(errors))
    st = data["structure"]
    return TrackStructure(name=data["meta"]["name"], kind=st["kind"], mass=float(st["mass"]),
                          stiffness=float(st["stiffness"]), damping=float(st["damping"]),
                          source=data["meta"]["source"], path=str(path),
                          sha256=hashlib.sha256(path.read_bytes()).hexdigest())


def _number_problem(value, unit: str, bounds) -> str | None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"must be a number ({unit})"
    if not math.isfinite(value):
        return "must be finite"
    if bounds is not None and not bounds[0] <= value <= bounds[1]:
        return (f"outside the plausible range {bounds[0]:g}-{bounds[1]:g} {unit} of a railway "
                "track (a unit mistake?)")
    if bounds is None and not value > 0:
        return "must be positive"
    return None


def _validate(data: dict, origin: str) -> list[str]:
    errors = []
    for section in data:
        if section not in _SECTIONS:
            errors.append(f"{origin}: unknown section [{section}]{closest(section, _SECTIONS)}; "
                          f"sections: {', '.join(_SECTIONS)}")
    for section in ("meta", "structure"):
        if not isinstance(data.get(section), dict):
            errors.append(f"{origin}: missing section [{section}]")
    for section, keys in _SECTIONS.items():
        table = data.get(section)
        if not isinstance(table, dict):
            continue
        for key in table:
            if key not in keys:
                errors.append(f"{origin}: unknown key {section}.{key}{closest(key, keys)}")
    meta = data.get("meta") if isinstance(data.get("meta"), dict) else {}
    for key in ("name", "source"):
        if not isinstance(meta.get(key), str) or not meta.get(key):
            errors.append(f"{origin}: meta.{key} is missing or not a non-empty string")
    st = data.get("structure") if isinstance(data.get("structure"), dict) else None
    if st is not None:
        if st.get("kind") not in TRACK_KINDS:
            errors.append(f"{origin}: structure.kind = {st.get('kind')!r}: must be one of "
                          f"{', '.join(TRACK_KINDS)}{closest(str(st.get('kind')), TRACK_KINDS)}")
        for key, bounds in PLAUSIBLE_TRACK_RANGES.items():
            if key not in st:
                errors.append(f"{origin}: structure.{key} is missing "
                              f"({_STRUCTURE_UNITS[key]} per wheel)")
                continue
            problem = _number_problem(st[key], _STRUCTURE_UNITS[key], bounds)
            if problem:
                errors.append(f"{origin}: structure.{key} = {st[key]!r}: {problem}")
    derivation = data.get("derivation")
    if isinstance(derivation, dict) and st is not None and not errors:
        for key, unit in DERIVATION_KEYS.items():
            if key not in derivation:
                errors.append(f"{origin}: derivation.{key} is missing ({unit})")
                continue
            problem = _number_problem(derivation[key], unit, None)
            if problem:
                errors.append(f"{origin}: derivation.{key} = {derivation[key]!r}: {problem}")
        if not errors:
            recipe = lumped_from_discrete_support(derivation)
            for key in ("mass", "stiffness", "damping"):
                if not math.isclose(float(st[key]), recipe[key], rel_tol=1e-3):
                    errors.append(f"{origin}: structure.{key} = {st[key]!r} is not the "
                                  f"[derivation]'s lumped value {recipe[key]:.6g} "
                                  f"{_STRUCTURE_UNITS[key]} (to 1e-3)")
    return errors
