# The version is written once, in project(grainscale VERSION ...) of the top-level CMakeLists.txt;
# the module and the CLI read the generated header (include/grainscale/version.hpp.in). The
# expected value is parsed here from CMakeLists.txt itself, not taken from the module.
import os
import re
import subprocess

import pytest

import grainscale
from conftest import CLI

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")


def project_version():
    with open(os.path.join(ROOT, "CMakeLists.txt"), encoding="utf-8") as f:
        m = re.search(r"project\(grainscale VERSION (\d+\.\d+\.\d+)", f.read())
    assert m, "project(grainscale VERSION ...) not found in CMakeLists.txt"
    return m.group(1)


def test_module_version_is_the_project_version():
    assert grainscale.__version__ == project_version()


def test_cli_version_is_the_project_version():
    if not CLI:
        pytest.skip("GRAINSCALE_CLI is not set (run the tests through ctest)")
    out = subprocess.run([CLI, "--version"], check=True, capture_output=True, text=True)
    assert out.stdout.strip() == "grainscale " + project_version()
