"""The report's items in the order they run and appear: key, title, the paper item each
reproduces (None: beyond the paper), what it shows, and the function that makes it."""

from __future__ import annotations

from .context import Item
from .items import beyond, equipment, exudyn, isolator, paper_linear, sources

__all__ = ["ITEMS"]

ITEMS = (
    Item("fig02", "Fig. 2 — absorber amplification and fixed points", "Fig. 2",
         "acceleration amplification of the main system vs λ for ζ = 0, ∞ and the optimum, "
         "with P and Q marked, at the μ of the item's table (the paper's 0.1 for its vehicle, "
         "else the vehicle's own m_e/m_b)", paper_linear.fig02),
    Item("table2", "Table 2/3 (linear) — modes of the linear model", "Table 2/3 (linear)",
         "modal frequencies and damping ratios without (and with) absorber", paper_linear.table2),
    Item("fig04", "Fig. 4 — track spectrum", "Fig. 4",
         "the track spectrum (spatial and at 350 km/h)", paper_linear.fig04),
    Item("fig05", "Fig. 5 — car body bounce and pitch PSD", "Fig. 5",
         "car body bounce and pitch acceleration PSD at 350 km/h, with/without absorber",
         paper_linear.fig05),
    Item("fig06", "Fig. 6 — PSD above the bogies", "Fig. 6",
         "acceleration PSD above the leading and trailing bogie at 350 km/h, with/without "
         "absorber", paper_linear.fig06),
    Item("fig07", "Fig. 7 — Sperling index vs speed", "Fig. 7",
         "Sperling index at centre, above leading bogie, above trailing bogie vs speed "
         "(200–400 km/h), with/without absorber", paper_linear.fig07),
    Item("fig08", "Fig. 8 — mass and inertia ratio", "Fig. 8",
         "bounce PSD for several mass ratios μ_m; pitch PSD for several inertia ratios μ_J "
         "(each absorber re-tuned)", paper_linear.fig08),
    Item("fig09", "Fig. 9 — disc spring curves", "Fig. 9",
         "disc spring force–deflection curves for several α", isolator.fig09),
    Item("fig12", "Fig. 12 — HSLDS isolator stiffness", "Fig. 12",
         "HSLDS isolator stiffness–displacement curve with k_a,opt", isolator.fig12),
    Item("fig13", "Fig. 13 — static deflection", "Fig. 13",
         "static deflection: HSLDS vs linear isolator over the suspension frequency",
         isolator.fig13),
    Item("fig15", "Fig. 15 — Exudyn (Welch) vs PEM", "Fig. 15",
         "car body centre acceleration PSD: Exudyn nonlinear (Welch) vs linear PEM, 350 km/h",
         exudyn.fig15),
    Item("table3", "Table 3 — linear model vs Exudyn model", "Table 3",
         "modal frequencies/damping: linear model vs Exudyn model", exudyn.table3),
    Item("fig16", "Fig. 16 — equipment suspension stiffness", "Fig. 16",
         "car body bounce PSD vs equipment suspension stiffness (4 mounts), and the optimum",
         exudyn.fig16),
    Item("amplitude", "Beyond: amplitude study (HSLDS nonlinearity)", None,
         "where the HSLDS isolators leave their working range as the irregularity grows",
         exudyn.amplitude),
    Item("sweep16", "Beyond: Fig. 16 on the nonlinear model (sweep)", None,
         "the equipment-stiffness study with every point an Exudyn run", exudyn.sweep16),
    Item("optimisation", "Beyond: absorber optimisation", None,
         "k_e, c_e and l_e minimising the worst Sperling index over 200–400 km/h, beside the "
         "paper's fixed-point design", beyond.optimisation),
    Item("monte_carlo", "Beyond: Monte Carlo over track seeds", None,
         "mean and spread of the Exudyn Welch PSD against PEM over track seeds",
         beyond.monte_carlo),
    Item("bending", "Beyond: flexible car body — first bending frequency", None,
         "W_z at the centre and above the bogies vs the car body's first bending frequency "
         "6–14 Hz, with and without the equipment absorber, the rigid body as the limit",
         beyond.bending),
    Item("equipment_frequency", "Beyond: equipment suspension on the rigid and flexible body",
         None, "W_z vs equipment suspension frequency 0.5–15 Hz: the soft HSLDS design for the "
         "rigid modes against a bending absorber, with each body's best frequency",
         beyond.equipment_frequency),
    Item("wheel_rail", "Beyond: wheel-rail forces over a dipped joint", None,
         "the wheelsets as bodies on Hertzian contacts on a lumped track (p2-reference, "
         "ballasted): P2 forces against speed and dip angle beside the P2 formula; on the rigid "
         "track (the limit): largest and smallest wheel force and contact loss against the joint "
         "depth", beyond.wheel_rail),
    Item("hslds_tolerance", "Beyond: HSLDS mount tolerances", None,
         "the HSLDS mount under disc-force (±5 %), equipment-mass (±10 %) and rubber (±15 %) "
         "tolerances, as built and with the seat re-set: equilibrium offset, tangent "
         "stiffness, working-range margin, and on the Exudyn model W_z and peak travel",
         beyond.hslds_tolerance),
    Item("isolation", "Beyond: isolating an equipment unit's own vibration", None,
         "the force converter_front's own 150 N at 25 Hz puts into the car body against "
         "frequency: spring-damper, HSLDS (linearised tangent) and three-element mount at the "
         "same static load, with the W_z cost of each at 350 km/h", sources.isolation),
    Item("mount_joint", "Beyond: the two converters' mounts tuned together", None,
         "stiffness and damping of converter_front and converter_rear against the worst "
         "point's W_z over speed, within static sag and support travel limits, before and "
         "after", sources.mount_joint),
    Item("placement", "Beyond: where to hang an equipment unit", None,
         "W_z at the centre and above both bogies, and their worst, against the position of "
         "one unit along the car body, flexible and rigid, the first bending mode's nodes "
         "marked", equipment.placement),
    Item("layout", "Beyond: the layout of a car with several units", None,
         "every unit as a passive mass on stiff mounts, as a tuned absorber and on HSLDS "
         "mounts: worst-point W_z over speed and each unit's static sag", equipment.layout),
)
