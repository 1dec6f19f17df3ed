"""Shared fixtures: the default model config, the vehicle model built from it, and the
default 85 m/s trim. All session-scoped: building the CasADi functions takes ~0.3 s and the
trim NLP ~0.1 s, and none of the tests mutates them (configs are frozen pydantic models)."""

import pytest

from supercav_cli import api
from supercav_cli.config import load_model_config
from supercav_cli.model.vehicle import VehicleModel


@pytest.fixture(scope="session")
def model_config():
    return load_model_config()


@pytest.fixture(scope="session")
def model(model_config):
    return VehicleModel(model_config)


@pytest.fixture(scope="session")
def trim85(model_config, model):
    return api.trim(model_config, model)
