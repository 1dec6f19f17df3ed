"""Regenerate configs/schemas/*.json, the JSON Schemas of the config files, from the pydantic
models (supercav_cli/config/json_schemas.py). Run after changing a config model:

    python scripts/write_schemas.py

tests/unit/test_config_schemas.py fails while a shipped schema differs from the generated one.
"""

from pathlib import Path

from supercav_cli.config.json_schemas import write_schemas

if __name__ == "__main__":
    folder = Path(__file__).resolve().parents[1] / "configs" / "schemas"
    for path in write_schemas(folder):
        print(f"wrote {path}")
