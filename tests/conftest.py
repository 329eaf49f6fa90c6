"""Settings for the whole suite."""

import pytest


@pytest.fixture(autouse=True, scope="session")
def no_conversion_cache():
    """No test reads or writes the user's cache of converted parts; its own tests set a folder."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("CSGPT_CACHE", "")
        yield
