import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def repo():
    return REPO


@pytest.fixture(scope="session")
def paper_flight():
    import rocketsim

    return rocketsim.simulate(fidelity="point-mass")


@pytest.fixture(scope="session")
def rigid_flight():
    import rocketsim

    return rocketsim.simulate()


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: builds a release wheel (deselect with -m 'not slow')")
