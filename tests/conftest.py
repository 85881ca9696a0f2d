import os
import signal

import matplotlib
import pytest

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def ctrl_c():
    """SIGINT as Ctrl-C in this process (Python's default handler) for the test, however the
    suite was started: a background job or ``nohup ... &`` starts it with SIGINT ignored."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


@pytest.fixture
def vehicle():
    from rail_mbs.vehicle.definition import Vehicle

    return Vehicle.load()


@pytest.fixture
def run_cli(capsys):
    """Run ``rail-mbs`` in-process; returns (status, stdout, stderr)."""
    from rail_mbs.cli import main

    def run(*argv):
        try:
            status = main([str(a) for a in argv])
        except SystemExit as exc:  # argparse errors and --help
            status = exc.code
        out = capsys.readouterr()
        return status, out.out, out.err

    return run
