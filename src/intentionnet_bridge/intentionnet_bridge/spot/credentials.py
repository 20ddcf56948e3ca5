"""Spot credentials from the environment or a file given by path: never from a config file, never logged."""

from __future__ import annotations

import os
import stat
from dataclasses import dataclass, field
from pathlib import Path

import yaml

USERNAME_VAR, PASSWORD_VAR = 'BOSDYN_CLIENT_USERNAME', 'BOSDYN_CLIENT_PASSWORD'  # the SDK's own names


class CredentialsError(ValueError):
    """Credentials are missing or unreadable; the message never contains the password."""


@dataclass(frozen=True)
class Credentials:
    """A username and a password that stays out of repr, logs and tracebacks."""

    username: str
    password: str = field(repr=False)


def load_credentials(path: str | None = None, environ: dict[str, str] | None = None) -> Credentials:
    """From a YAML file {username, password} when a path is given, else from BOSDYN_CLIENT_USERNAME/PASSWORD."""
    environ = os.environ if environ is None else environ
    if path:
        return _from_file(Path(path))
    username, password = environ.get(USERNAME_VAR), environ.get(PASSWORD_VAR)
    if not username or not password:
        raise CredentialsError(f'no Spot credentials: set {USERNAME_VAR} and {PASSWORD_VAR}, '
                               'or give credentials_file (a YAML file with username and password)')
    return Credentials(username, password)


def _from_file(path: Path) -> Credentials:
    """Read and check a credentials file (it must not be readable by other users)."""
    try:
        mode = path.stat().st_mode
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise CredentialsError(f'{path}: cannot read the credentials file ({type(exc).__name__})') from None
    if mode & (stat.S_IRGRP | stat.S_IROTH):
        raise CredentialsError(f'{path}: readable by other users; run chmod 600 {path}')
    fields = ('username', 'password')
    if not isinstance(data, dict) or not all(isinstance(data.get(k), str) and data[k] for k in fields):
        raise CredentialsError(f'{path}: expected a YAML mapping with non-empty "username" and "password"')
    return Credentials(data['username'], data['password'])
