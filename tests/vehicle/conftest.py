import warnings

import pytest


@pytest.fixture(autouse=True)
def _quiet_reference_warning():
    # the HLFS loader announces a unit reinterpretation of the study once; not our concern here
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="HLFS reference")
        yield
