"""Collection rules for the whole checkout (tests/, techniques/, targets/)."""
from shadergen.testing import skip_unemitted


def pytest_collection_modifyitems(config, items):
    # a target with a form of only some techniques (target.toml `techniques`, e.g. cpp)
    # deselects the tests of the others (shadergen.testing.skip_unemitted)
    skip_unemitted(config, items)
