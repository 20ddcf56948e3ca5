"""Map-lite: site bundles of an OSM walking graph, binarised floor plans and the Exit connectivity graph."""

from intentionnet_planner.maplite.gps_layer import GpsLayer, OsmError, UtmProjection, is_walkable, load_gps_layer
from intentionnet_planner.maplite.occupancy import (
    DEFAULT_ROBOT_RADIUS_M,
    MapFileError,
    OccupancyMap,
    load_map_yaml,
    write_map_yaml,
)
from intentionnet_planner.maplite.site import (
    MAPLITE_DEFAULTS,
    Exit,
    LocalMap,
    Place,
    Site,
    SiteError,
    load_site,
    parse_place,
)

__all__ = [
    'DEFAULT_ROBOT_RADIUS_M', 'MAPLITE_DEFAULTS', 'Exit', 'GpsLayer', 'LocalMap', 'MapFileError', 'OccupancyMap',
    'OsmError', 'Place', 'Site', 'SiteError', 'UtmProjection', 'is_walkable', 'load_gps_layer', 'load_map_yaml',
    'load_site', 'parse_place', 'write_map_yaml',
]
