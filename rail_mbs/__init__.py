"""rail_mbs: vertical ride dynamics of railway vehicles.

The package reads as its data flow, one subpackage per layer (imports point down):

- :mod:`rail_mbs.vehicle` — vehicle definitions (data), the one element list both engines use,
  the vocabulary of outputs, points and bands;
- :mod:`rail_mbs.track` — irregularity spectra, synthesised and measured profiles, wheel inputs;
- :mod:`rail_mbs.ride` — ride indices (Sperling, W_b, N_MV) and the PSD result both engines return;
- :mod:`rail_mbs.absorber`, :mod:`rail_mbs.isolator` — absorber theory, the HSLDS isolator;
- :mod:`rail_mbs.linear` — linear model, modes, PEM, covariance route;
- :mod:`rail_mbs.mbs` — the nonlinear Exudyn multibody model: build, runs, modes, comparison;
- :mod:`rail_mbs.studies`, :mod:`rail_mbs.sweep` — studies, and sweeps on a pool or Dask;
- :mod:`rail_mbs.report`, :mod:`rail_mbs.cli` — the reproduction report and the command line.

The main names are importable from here::

    from rail_mbs import (Vehicle, Scenario, LinearModel, load_spectrum, pem_psd, ride_indices,
                          simulate, load_simulation, compare_with_pem, run_sweep,
                          design_isolator, reproduce)

``pem_psd`` takes one speed (km/h) or a sequence of them.

SI units throughout; the physics is in docs/theory.md.
"""

__version__ = "0.1.0"

from .lazy import lazy_exports
from .linear.modal import modal_analysis
from .linear.model import LinearModel
from .linear.pem import pem_psd
from .mbs.simulation import SimulationResult, simulate
from .ride.indices import ride_indices
from .ride.psd import PSDResult
from .scenario import Scenario
from .track.spectra import load_spectrum
from .vehicle.definition import Vehicle

#: Names imported on first use (their modules pull in the sweep machinery, the isolator design
#: or every study; a command that needs none of them does not pay for them).
_LAZY = {
    "load_simulation": "rail_mbs.mbs.run_folder",
    "compare_with_pem": "rail_mbs.mbs.analysis",
    "run_sweep": "rail_mbs.sweep.run",
    "load_sweep": "rail_mbs.sweep.definition",
    "design_isolator": "rail_mbs.isolator.design",
    "reproduce": "rail_mbs.report.run",
    "load_folder": "rail_mbs.folders",
}

__all__ = [
    "__version__", "Vehicle", "Scenario", "LinearModel", "load_spectrum", "pem_psd",
    "ride_indices", "PSDResult", "simulate", "SimulationResult", "modal_analysis",
    *_LAZY,
]

__getattr__, __dir__ = lazy_exports(__name__, _LAZY)
