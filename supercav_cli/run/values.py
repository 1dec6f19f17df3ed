"""The numbers of a maneuver file that a run sets: which one a sweep means, and a config with
one of them replaced."""

from supercav_cli.config.errors import ConfigError
from supercav_cli.config.loader import maneuver_class, set_dotted, validate
from supercav_cli.families import family as family_of


def with_value(mcfg, key, value, where="maneuver", label=None):
    """The maneuver config with the number at the dotted ``key`` replaced, validated; an
    invalid value is reported as ``where: label: what is allowed`` (label: the key)."""
    data = mcfg.model_dump(mode="json")
    keys = set_dotted(data, key, value, where, {})
    return validate(maneuver_class(data, where, {}), data, where, {},
                    overrides={keys: (where, label or key)})


def swept_parameter(mcfg, name):
    """The family parameter called ``name`` (None: the family's own); a name that is not one
    is a ConfigError that lists the allowed ones."""
    fam = family_of(mcfg.family)
    p = fam.primary if name is None else fam.sweep_parameter(name)
    if p is None:
        allowed = ", ".join(q.name for q in fam.all_parameters())
        raise ConfigError(f"parameter '{name}' is not a number of a {mcfg.family} maneuver "
                          f"(allowed: {allowed}, or a dotted key of the maneuver file)")
    return p
