import pytest

from myofiber import params


@pytest.fixture(scope="session")
def paper():
    return params.resolve("paper")


@pytest.fixture(scope="session")
def reference():
    return params.resolve("reference")
