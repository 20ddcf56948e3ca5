"""Search: grid A* on floor plans and route search over the connectivity graph joined with the GPS layer."""

from intentionnet_planner.search.config import PlannerConfig
from intentionnet_planner.search.grid_astar import GridPlanner, NoPathError, PlanningError, grid_astar
from intentionnet_planner.search.route import Route, RouteSegment
from intentionnet_planner.search.route_planner import RoutePlanner, plan_route

__all__ = ['GridPlanner', 'NoPathError', 'PlannerConfig', 'PlanningError', 'Route', 'RoutePlanner', 'RouteSegment',
           'grid_astar', 'plan_route']
