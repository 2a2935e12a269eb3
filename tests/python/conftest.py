"""pytest set-up for srmt_fleet: the package from the build (SRMT_PYTHON_DIR, set by ctest to
<build>/python), the repository's files from SRMT_SOURCE_DIR."""
import os
import pathlib
import sys

import pytest

SOURCE = pathlib.Path(os.environ.get("SRMT_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
sys.path.insert(0, os.environ.get("SRMT_PYTHON_DIR", str(SOURCE / "build" / "release" / "python")))


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE


@pytest.fixture(scope="session")
def build_dir():
    return pathlib.Path(os.environ.get("SRMT_BUILD_DIR_ABS", SOURCE / "build" / "release"))
