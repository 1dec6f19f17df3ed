"""YAML configuration: schemas (pydantic) and a loader whose errors name file, line and field."""

from supercav_cli.config.loader import ConfigError, load_model_config, package_config  # noqa: F401
