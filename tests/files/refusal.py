"""One helper of the reader tests: a reader refuses a file with one line naming it."""

import pytest

from afstik.errors import InputError


def refused(read, path) -> str:
    """``read(path)`` raises one one-line `InputError` naming ``path``; its message."""
    with pytest.raises(InputError) as exc:
        read(path)
    msg = str(exc.value)
    assert "\n" not in msg and str(path) in msg
    return msg
