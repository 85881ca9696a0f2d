"""Modal analysis of a damped vehicle model with physically named modes (docs/theory.md §1).

Eigenvalues of the first-order system; damped frequency ``Im(lambda)/2pi``, natural frequency
``|lambda|/2pi``, damping ratio ``-Re(lambda)/|lambda|``. Each mode is named from its normalised
kinetic-energy shares ``m_j |phi_j|^2`` per DOF (diagonal mass matrix assumed, as for rigid bodies
about their centres). The same naming serves the linear and the Exudyn model. An equipment
unit's modes are "<name> bounce" and "<name> pitch" (the short form's: "absorber bounce",
"absorber pitch").

A three-element mount's series node is a first-order state: its real eigenvalue is no mode; it
is listed apart as ``"<unit> relaxation"`` (:class:`Relaxation`, :func:`linear_relaxations`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..vehicle.definition import Vehicle
from ..vehicle.elements import BENDING_ORDINALS, force_elements
from .model import LinearModel, state_matrix

__all__ = ["Mode", "Relaxation", "modal_analysis", "modes_to_json", "format_mode_table",
           "linear_modes", "linear_relaxations", "relaxations", "dof_category"]

# DOF name -> energy category. Bogie categories are split by phase / leading-trailing below.
_CATEGORY = {
    "z_b": "car body bounce", "theta_b": "car body pitch",
    "z_t1": "bogie bounce", "z_t2": "bogie bounce",
    "theta_t1": "bogie pitch", "theta_t2": "bogie pitch",
    "z_e": "absorber bounce", "theta_e": "absorber pitch",
}
# A flexible car body's bending coordinates q_b1, q_b2, ...: "car body first bending", ...
_CATEGORY.update({f"q_b{k}": f"car body {ordinal} bending"
                  for k, ordinal in enumerate(BENDING_ORDINALS, start=1)})
# Wheelset bodies z_w1 ... and, on a lumped track, the rail (track mass) under each, z_r1 ...
_CATEGORY.update({f"z_w{i}": "wheelset bounce" for i in range(1, 5)})
_CATEGORY.update({f"z_r{i}": "track bounce" for i in range(1, 5)})
#: The names of a wheelset's modes on a lumped track: the wheelset and the track mass moving
#: together on the track spring (P2), or against each other on the contact (P1).
P2_MODE_NAME = "P2: wheelset on the track"
P1_MODE_NAME = "P1: wheelset against the track"


@dataclass
class Mode:
    """One damped mode: name (docs/theory.md §1 rules), frequencies in Hz, damping ratio, eigenvalue
    (1/s), complex displacement shape and kinetic-energy share per DOF."""

    name: str
    frequency_hz: float          # damped
    natural_frequency_hz: float
    damping_ratio: float         # fraction of critical
    eigenvalue: complex
    shape: np.ndarray = field(repr=False)        # complex displacement shape, DOF order
    energy_shares: dict = field(repr=False, default_factory=dict)

    def to_json(self) -> dict:
        """The mode's entry of the ``rail-mbs modes --json`` document."""
        return {"name": self.name, "frequency_hz": float(self.frequency_hz),
                "natural_frequency_hz": float(self.natural_frequency_hz),
                "damping_ratio": float(self.damping_ratio)}


@dataclass
class Relaxation:
    """The real eigenvalue of a three-element support's series node: ``name`` "<unit>
    relaxation", the ``support`` element, eigenvalue (1/s), time constant -1/lambda (s) and
    corner frequency |lambda|/2pi (Hz)."""

    name: str
    support: str
    eigenvalue: float

    @property
    def time_constant_s(self) -> float:
        return -1.0 / self.eigenvalue

    def to_json(self) -> dict:
        return {"name": self.name, "support": self.support, "eigenvalue": self.eigenvalue,
                "time_constant_s": self.time_constant_s,
                "corner_frequency_hz": abs(self.eigenvalue) / (2 * np.pi)}


def modal_analysis(M, C, K, dof_names, state=None) -> list[Mode]:
    """Damped modes of ``M q'' + C q' + K q = 0``, sorted by damped frequency.

    Parameters
    ----------
    M, C, K : (n, n) arrays, SI (kg / kg m^2, N s/m, N/m).
    dof_names : names in :data:`rail_mbs.vehicle.elements.dof_names` convention (``z_b``, ``theta_b`` ...).
    state : optional system matrix of ``[q; q'; y]`` with further first-order states y (a
        three-element mount's series nodes, :meth:`LinearModel.state_space`); default the
        matrix of M, C, K.

    Overdamped (real) eigenvalue pairs are not oscillatory modes and are not returned.
    """
    M = np.asarray(M, dtype=float)
    n = M.shape[0]
    values, vectors = np.linalg.eig(state_matrix(M, C, K) if state is None else state)
    keep = values.imag > 1e-9 * np.abs(values).max()
    modes = []
    masses = np.diag(M)
    for lam, vec in zip(values[keep], vectors[:, keep].T):
        shape = vec[:n]
        energy = masses * np.abs(shape) ** 2
        shares = dict(zip(dof_names, energy / energy.sum()))
        modes.append(Mode("", float(lam.imag / (2 * np.pi)), float(abs(lam) / (2 * np.pi)),
                          float(-lam.real / abs(lam)), complex(lam), shape, shares))
    modes.sort(key=lambda m: m.frequency_hz)
    _name_modes(modes)
    return modes


def dof_category(dof: str) -> str:
    """The energy category (mode name stem) of a DOF: the vehicle's own DOFs as above, an
    equipment unit's ``z_<name>`` / ``theta_<name>`` as ``"<name> bounce"`` / ``"<name> pitch"``."""
    if dof in _CATEGORY:
        return _CATEGORY[dof]
    if dof.startswith("z_"):
        return f"{dof[2:]} bounce"
    if dof.startswith("theta_"):
        return f"{dof[6:]} pitch"
    raise ValueError(f"DOF name '{dof}': not a vehicle DOF")


def _category_shares(mode: Mode) -> dict:
    cats: dict[str, float] = {}
    for dof, share in mode.energy_shares.items():
        category = dof_category(dof)
        cats[category] = cats.get(category, 0.0) + share
    return cats


def _refine(category: str, mode: Mode) -> str:
    """Split the bogie categories: in-/anti-phase bounce, leading/trailing pitch."""
    shares, shape = mode.energy_shares, dict(zip(mode.energy_shares, mode.shape))
    if category == "bogie bounce":
        phase = (shape["z_t1"] * np.conj(shape["z_t2"])).real
        return "bogie bounce (in-phase)" if phase > 0 else "bogie bounce (anti-phase)"
    if category == "bogie pitch":
        return "leading bogie pitch" if shares["theta_t1"] >= shares["theta_t2"] \
            else "trailing bogie pitch"
    if category in ("wheelset bounce", "track bounce") and any(d.startswith("z_r")
                                                               for d in shape):
        wheel = max((d for d in shape if d.startswith("z_w")), key=lambda d: shares[d])
        rail = f"z_r{wheel[3:]}"
        if rail in shape:
            return P2_MODE_NAME if (shape[wheel] * np.conj(shape[rail])).real > 0 \
                else P1_MODE_NAME
    return category


def _name_modes(modes: list) -> None:
    for mode in modes:
        ranked = sorted(_category_shares(mode).items(), key=lambda kv: -kv[1])
        top, share = ranked[0]
        if share > 0.5 or len(ranked) == 1:
            name = _refine(top, mode)
        else:
            name = f"{_refine(top, mode)} + {_refine(ranked[1][0], mode)}"
        mode.name = name
    # The two bogie pitch modes are (nearly) degenerate, so their eigenvectors may mix the two
    # bogies arbitrarily: give "leading" to the one with the larger leading-bogie share, ties
    # broken by order, and "trailing" to the other.
    pitch = [m for m in modes if m.name in ("leading bogie pitch", "trailing bogie pitch")]
    if len(pitch) == 2:
        first, second = pitch
        lead_first = first.energy_shares["theta_t1"] >= second.energy_shares["theta_t1"]
        first.name, second.name = (("leading bogie pitch", "trailing bogie pitch") if lead_first
                                   else ("trailing bogie pitch", "leading bogie pitch"))


def modes_to_json(modes, relaxation_list=()) -> dict:
    """The ``rail-mbs modes --json`` document; ``relaxations`` when there are any."""
    doc = {"modes": [m.to_json() for m in sorted(modes, key=lambda m: m.frequency_hz)]}
    if relaxation_list:
        doc["relaxations"] = [r.to_json() for r in relaxation_list]
    return doc


def format_mode_table(modes, title: str = "", relaxation_list=()) -> str:
    """Plain-text table: name, damped and natural frequency (Hz), damping ratio (%); then the
    relaxations (real eigenvalues, no modes) with their time constants."""
    lines = [title] if title else []
    lines.append(f"{'mode':<40} {'f_d (Hz)':>9} {'f_n (Hz)':>9} {'zeta (%)':>9}")
    for m in modes:
        lines.append(f"{m.name:<40} {m.frequency_hz:9.3f} {m.natural_frequency_hz:9.3f} "
                     f"{100 * m.damping_ratio:9.2f}")
    if relaxation_list:
        lines.append(f"{'relaxation (real eigenvalue, no mode)':<40} {'lambda (1/s)':>12} "
                     f"{'tau (s)':>10}  support")
        for r in relaxation_list:
            lines.append(f"{r.name:<40} {r.eigenvalue:12.4g} {r.time_constant_s:10.4g}  "
                         f"{r.support}")
    return "\n".join(lines)


def linear_modes(vehicle: Vehicle):
    """Damped modes of the linear model (named, sorted by frequency), three-element mounts'
    series nodes included in the state."""
    model = LinearModel.from_vehicle(vehicle)
    state = model.state_space()[0] if model.branches else None
    return modal_analysis(model.M, model.C, model.K, model.dofs, state)


def relaxations(model: LinearModel) -> list[Relaxation]:
    """The real eigenvalues of the three-element supports' series nodes, one per support: the
    eigenvector whose largest component is that node's state (slowest first)."""
    if not model.branches:
        return []
    n = model.n_dof
    values, vectors = np.linalg.eig(model.state_space()[0])
    real = np.abs(values.imag) <= 1e-9 * np.abs(values).max()
    units = {e.name: e.unit for e in force_elements(model.vehicle)}
    out = []
    for lam, vec in zip(values[real], vectors[:, real].T):
        y = np.abs(vec[2 * n:])
        j = int(np.argmax(y))
        if y[j] >= np.abs(vec[:n]).max():
            support = model.branches[j].name
            out.append(Relaxation(f"{units[support]} relaxation", support, float(lam.real)))
    return sorted(out, key=lambda r: -r.eigenvalue)


def linear_relaxations(vehicle: Vehicle) -> list[Relaxation]:
    """:func:`relaxations` of the vehicle's linear model."""
    return relaxations(LinearModel.from_vehicle(vehicle))
