import pytest

import flexsym


@pytest.fixture(scope="session")
def exact():
    return flexsym.load("hub_beam", method="exact")


@pytest.fixture(scope="session")
def derivation():
    from flexsym.derive.config import load_config
    from flexsym.derive.model import derive_configuration
    return derive_configuration(load_config("hub_beam"))
