"""Shared fixtures: the default model config, the vehicle model built from it, and the
default 85 m/s trim. All session-scoped: building the CasADi functions takes ~0.3 s and the
trim NLP ~0.1 s, and none of the tests mutates them (configs are frozen pydantic models).

Tests write only into temporary folders: the compiled-code cache (solve/compiled.py) is a
folder of this session's temporary directory, shared with the CLI subprocesses through
SUPERCAV_CACHE, and hypothesis keeps no example database.

Layers: ``unit/`` (physics against hand numbers, derivatives, schemes, meshes; fast),
``problem/`` (maneuvers solved through the library, checked by ``helpers.checks``),
``cli/`` (the command line, files, figures, sweeps), ``robustness/`` (bad input, signals).
``pytest -m "not slow"`` runs the fast subset.
"""

import os
import tempfile

import pytest
from helpers.scopes import shared
from hypothesis import settings

settings.register_profile("supercav", database=None, deadline=None)
settings.load_profile("supercav")

# before anything imports supercav_cli.solve.compiled: the session's own compiled-code cache,
# made by the first process (pytest-xdist's workers inherit it) and removed when it ends
if "SUPERCAV_TEST_CACHE" not in os.environ:
    _CACHE = tempfile.TemporaryDirectory(prefix="supercav-test-cache-")
    os.environ["SUPERCAV_TEST_CACHE"] = _CACHE.name
os.environ["SUPERCAV_CACHE"] = os.environ["SUPERCAV_TEST_CACHE"]


@pytest.fixture(scope=shared("session"))
def model_config():
    from supercav_cli.config.loader import load_model_config

    return load_model_config()


@pytest.fixture(scope=shared("session"))
def model(model_config):
    from supercav_cli.config.physics import build_model

    return build_model(model_config)


@pytest.fixture(scope=shared("session"))
def trim85(model_config, model):
    from supercav_cli import api

    return api.trim(model_config, model)


@pytest.fixture(scope=shared("session"))
def delayed_model(model_config):
    """The default model with the delayed (Logvinovich) cavity (environment.cavitation.memory)."""
    from supercav_cli.config.physics import build_model

    env = model_config.environment
    env = env.model_copy(update={"cavitation": env.cavitation.model_copy(
        update={"memory": "delayed"})})
    return build_model(model_config.model_copy(update={"environment": env}))
