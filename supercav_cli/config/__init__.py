"""YAML configuration, on both sides of the maneuver families (supercav_cli/families).

Below them: the schemas (``schema``: pydantic models of the model config and of what every
maneuver file has), the numbers derived from a validated config (``physics``) and the fly
scenario (``scenario``); a family's config class extends ``schema.ManeuverBase``. Above them:
the ``loader``, which reads a file into its validated model (a maneuver file into its family's
class) with errors that name file, line and field. At the top, beside the figures: the shipped
configs (``catalog``) and their JSON Schemas (``json_schemas``).

This package imports none of its modules, so that a family importing the schemas does not
import the loader, which imports the families (that would be a cycle): import
``supercav_cli.config.loader`` for ``load_model_config``, ``package_config``, ...
"""
