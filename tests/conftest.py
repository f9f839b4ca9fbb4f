import shutil

import pytest

from myofiber import params


@pytest.fixture(scope="session")
def paper():
    return params.resolve("paper")


@pytest.fixture(scope="session")
def reference():
    return params.resolve("reference")


@pytest.fixture
def params_copy(tmp_path):
    """A writable copy of the project's config/params (overlays to add or break)."""
    d = tmp_path / "params"
    shutil.copytree(params.config_dir() / "params", d)
    return d
