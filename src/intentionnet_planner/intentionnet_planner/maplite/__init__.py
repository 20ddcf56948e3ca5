"""Map-lite: site bundles of an OSM walking graph, binarised floor plans and the Exit connectivity graph."""

from intentionnet_planner.maplite.occupancy import (
    DEFAULT_ROBOT_RADIUS_M,
    MapFileError,
    OccupancyMap,
    load_map_yaml,
    write_map_yaml,
)

__all__ = ['DEFAULT_ROBOT_RADIUS_M', 'MapFileError', 'OccupancyMap', 'load_map_yaml', 'write_map_yaml']
