"""GPS fixes in the site's UTM zone, and the tests that decide whether a fix can be trusted."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import yaml
from pyproj import CRS, Transformer
from pyproj.exceptions import CRSError

# sensor_msgs/NavSatStatus and NavSatFix constants, repeated so this module needs no ROS.
STATUS_FIX = 0
COVARIANCE_TYPE_UNKNOWN = 0

# Fix qualities reported in the status.
GOOD = 'good'
NO_FIX = 'no_fix'
UNKNOWN_COVARIANCE = 'unknown_covariance'
POOR_COVARIANCE = 'poor_covariance'
JUMP = 'jump'
INCONSISTENT = 'inconsistent'  # good on its own, but far from the odometry-propagated pose


@dataclass(frozen=True)
class GpsFix:
    """One NavSatFix reduced to what the localiser needs."""

    stamp: float
    latitude: float
    longitude: float
    status: int
    horizontal_std_m: float  # inf when the receiver does not report a covariance

    def is_finite(self) -> bool:
        """NaN or inf coordinates cannot be projected."""
        return math.isfinite(self.latitude) and math.isfinite(self.longitude) and math.isfinite(self.stamp)


def horizontal_std(covariance: list[float], covariance_type: int) -> float:
    """Worse of the east and north standard deviations of a NavSatFix covariance (ENU, row-major)."""
    if covariance_type == COVARIANCE_TYPE_UNKNOWN:
        return math.inf
    worst = max(covariance[0], covariance[4])
    return math.sqrt(worst) if math.isfinite(worst) and worst >= 0.0 else math.inf


class UtmProjector:
    """WGS84 latitude/longitude to easting/northing in one UTM zone (the site's)."""

    def __init__(self, epsg: int):
        try:
            crs = CRS.from_epsg(epsg)
        except CRSError as exc:
            raise ValueError(f'utm_epsg: EPSG:{epsg} is not a known coordinate system') from exc
        if not crs.is_projected or 'UTM' not in crs.name:
            raise ValueError(f'utm_epsg: EPSG:{epsg} ({crs.name}) is not a UTM zone (expected 326xx or 327xx)')
        self.epsg = epsg
        self._forward = Transformer.from_crs(4326, crs, always_xy=True)

    def to_utm(self, latitude: float, longitude: float) -> tuple[float, float]:
        """(easting, northing) in metres."""
        easting, northing = self._forward.transform(longitude, latitude)
        return float(easting), float(northing)


@dataclass(frozen=True)
class DeniedZone:
    """A disc in UTM where GPS is not trusted (beside a building: multipath, shadowing)."""

    easting: float
    northing: float
    radius_m: float

    def contains(self, easting: float, northing: float) -> bool:
        """Whether a point lies inside the disc."""
        return math.hypot(easting - self.easting, northing - self.northing) <= self.radius_m


def parse_denied_zones(text: str) -> list[DeniedZone]:
    """Zones written `E,N,R; E,N,R` (UTM metres); an empty string means none."""
    zones = []
    for item in filter(None, (part.strip() for part in text.split(';'))):
        try:
            easting, northing, radius = (float(value) for value in item.split(','))
        except ValueError as exc:
            raise ValueError(f'gps_denied_zones: "{item}" is not EASTING,NORTHING,RADIUS in metres') from exc
        if radius <= 0.0:
            raise ValueError(f'gps_denied_zones: "{item}" needs a positive radius')
        zones.append(DeniedZone(easting, northing, radius))
    return zones


def denied_zones_from_site(site_path: str | Path, projector: UtmProjector, radius_m: float) -> list[DeniedZone]:
    """A zone around every Exit of a site bundle that has a `gps` point: building entrances are near walls."""
    path = Path(site_path)
    manifest = path / 'site.yaml' if path.is_dir() else path
    try:
        site = yaml.safe_load(manifest.read_text()) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise ValueError(f'site_bundle: cannot read {manifest}: {exc}') from exc
    exits = site.get('exits', []) if isinstance(site, dict) else None
    if not isinstance(exits, list):
        raise ValueError(f'{manifest}: "exits" must be a list')
    zones = []
    for index, exit_ in enumerate(exits):
        point = exit_.get('gps') if isinstance(exit_, dict) else None
        if point is None:
            continue
        if not (isinstance(point, list) and len(point) == 2):
            raise ValueError(f'{manifest}: exits[{index}].gps must be [lat, lon], got {point!r}')
        zones.append(DeniedZone(*projector.to_utm(float(point[0]), float(point[1])), radius_m))
    return zones


@dataclass
class FixGate:
    """Grades fixes: receiver status, covariance, then a speed-gated jump test against the last accepted fix."""

    max_horizontal_std_m: float
    max_speed_mps: float
    jump_sigma: float
    _reference: tuple[float, float, float] | None = None  # (stamp, easting, northing) of the last accepted fix

    def grade(self, fix: GpsFix, easting: float, northing: float) -> str:
        """One of GOOD, NO_FIX, UNKNOWN_COVARIANCE, POOR_COVARIANCE, JUMP; `accept` makes a fix the reference."""
        if fix.status < STATUS_FIX:
            return NO_FIX
        if math.isinf(fix.horizontal_std_m):
            return UNKNOWN_COVARIANCE
        if fix.horizontal_std_m > self.max_horizontal_std_m:
            return POOR_COVARIANCE
        if self._reference is not None and not self.consistent(self._reference, fix, easting, northing):
            return JUMP
        return GOOD

    def consistent(self, earlier: tuple[float, float, float], fix: GpsFix, easting: float, northing: float) -> bool:
        """Whether the robot could have walked from an earlier fix to this one (max speed, plus the fix's sigma)."""
        stamp, last_e, last_n = earlier
        allowed = self.max_speed_mps * (fix.stamp - stamp) + self.jump_sigma * fix.horizontal_std_m
        return math.hypot(easting - last_e, northing - last_n) <= allowed

    def accept(self, fix: GpsFix, easting: float, northing: float) -> None:
        """The fix was used (or would be, outside GPS mode): later fixes are judged against it."""
        self._reference = (fix.stamp, easting, northing)

    def reset(self) -> None:
        """Forget the reference fix (after a re-anchoring the old one says nothing)."""
        self._reference = None
