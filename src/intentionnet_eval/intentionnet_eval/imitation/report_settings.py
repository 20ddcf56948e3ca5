"""What an evaluation report drove under (worlds, route seeds, the episode-changing config), and whether an earlier
report drove the same, so `evaluate-policy --against` can pair their controllers route by route."""

from __future__ import annotations

import hashlib
import json
from typing import Any

from intentionnet_common.config import ConfigError
from intentionnet_eval.imitation.config import DEFAULTS

# the config sections that change an episode
PAIRED_SECTIONS = ('sim', 'episode', 'expert', 'dart', 'scan_matching', 'planner', 'routes')
# episode keys that say how a policy is run, not which routes or rules: like the checkpoint, they belong to the
# controller (its row in the report), so a report of the plain policy pairs with one of it mirror-averaged
CONTROLLER_KEYS = ('mirror_average',)


def route_seeds(seed: int | list[int] | tuple[int, ...]) -> tuple[int, ...]:
    """One seed or several, as a tuple."""
    return (seed,) if isinstance(seed, int) else tuple(seed)


def report_seed(seeds: tuple[int, ...]) -> int | list[int]:
    """The report's seed: a number for one, a list for several (as a one-seed report has always said)."""
    return seeds[0] if len(seeds) == 1 else list(seeds)


def evaluation_settings(sources, episodes_per_world: int, seed: int | tuple[int, ...], localisation: str,
                        config: dict[str, Any]) -> dict[str, Any]:
    """What decides the routes and how they are driven, as the report's JSON holds it."""
    setup = {'worlds': [s.name for s in sources], 'episodes_per_world': episodes_per_world,
             'seed': report_seed(route_seeds(seed)),
             'localisation': localisation,
             'sensor_noise_seeded_per_episode': True,   # since the twenty-sixth session: before, a worker's earlier
                                                        # runs on the same world changed a run's odometry errors
             **{section: config[section] for section in PAIRED_SECTIONS}}
    setup['episode'] = {key: value for key, value in config['episode'].items() if key not in CONTROLLER_KEYS}
    return as_json(setup)


def controller_settings(config: dict[str, Any]) -> dict[str, Any]:
    """How the config runs a policy (the CONTROLLER_KEYS of its episode section)."""
    return {key: config['episode'][key] for key in CONTROLLER_KEYS}


def as_json(value: Any) -> Any:
    """VALUE as it reads back from JSON (tuples as lists, other objects as text), so settings compare as stored."""
    return json.loads(json.dumps(value, sort_keys=True, default=str))


def settings_digest(settings: dict[str, Any]) -> str:
    """Two reports with the same digest drove the same routes under the same rules (with the same code), so their
    controllers can be paired route by route."""
    return hashlib.sha256(json.dumps(settings, sort_keys=True).encode()).hexdigest()


def setting_differences(earlier: dict[str, Any], now: dict[str, Any], defaults: dict[str, Any],
                        prefix: str = '') -> tuple[list[str], list[str]]:
    """(differences, keys added since at their default) between an earlier report's settings and this run's.

    A key added to the settings after the earlier report was written, set here to its default, is no difference:
    a new setting's default keeps the behaviour from before it (the rule every new key follows)."""
    differences: list[str] = []
    added: list[str] = []
    for key in sorted(set(earlier) | set(now)):
        name, default = f'{prefix}{key}', defaults.get(key)
        if key not in now:
            differences.append(f'{name} (only in the earlier report)')
        elif key not in earlier and now[key] == default:
            added.append(f'{name} = {json.dumps(now[key])}')
        elif key not in earlier:
            differences.append(f'{name} (new since the earlier report, not at its default here)')
        elif isinstance(earlier[key], dict) and isinstance(now[key], dict):
            more, new = setting_differences(earlier[key], now[key], default if isinstance(default, dict) else {},
                                            f'{name}.')
            differences += more
            added += new
        elif earlier[key] != now[key]:
            differences.append(f'{name}: {json.dumps(earlier[key])} there, {json.dumps(now[key])} here')
    return differences, added


def check_same_settings(spec: str, earlier: dict[str, Any], settings: dict[str, Any]) -> list[str]:
    """Refuse a report that drove other routes or rules, naming the settings that differ where it stored them;
    returns the settings added since it was written, taken at their defaults."""
    digest = settings_digest(settings)
    if earlier.get('settings_sha256') == digest:
        return []
    if 'settings' not in earlier:   # reports before the twenty-fifth session stored only the digest
        raise ConfigError(f'--against {spec}: the report drove other worlds, routes or settings than this run '
                          f'(settings_sha256 {earlier.get("settings_sha256")} against {digest}); drive both here')
    differences, added = setting_differences(earlier['settings'], settings, as_json(DEFAULTS))
    if differences:
        raise ConfigError(f'--against {spec}: the report drove other worlds, routes or settings than this run: '
                          f'{"; ".join(differences[:8])}{" ..." if len(differences) > 8 else ""}; drive both here')
    return added
