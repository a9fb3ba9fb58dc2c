"""afstik._extras: an optional extra imports, or fails with one line naming the pip command."""

import doctest

import pytest

from afstik import _extras
from afstik._extras import require_extra
from afstik.errors import AfstikError


def test_missing_extra_is_one_line_with_the_install_command():
    with pytest.raises(AfstikError) as info:
        require_extra("afstik_no_such_module", "robots", "URDF robots need X", "pin, scipy")
    assert str(info.value) == "URDF robots need X: pip install 'afstik[robots]' (pin, scipy)"
    with pytest.raises(AfstikError, match=r"^Y needs Z: pip install 'afstik\[mujoco\]'$"):
        require_extra("afstik_no_such_module.sub", "mujoco", "Y needs Z")


def test_installed_module_is_returned():
    import json

    assert require_extra("json", "none", "unused") is json
    # not yet imported: the slow path imports it
    assert require_extra("afstik._version", "none", "unused").__name__ == "afstik._version"


def test_docstring_example():
    failures, _ = doctest.testmod(_extras)
    assert failures == 0
