# Demo site drawn by intentionnet_planner/maplite/demo_campus.py: do not edit, regenerate.
name: demo_campus
description: 'Project-authored demo campus near Northwestern University: Lab (2 floors), Library, linkway.'
gps_layer:
  osm: campus.osm
local_maps:
- id: lab_l1
  map: floorplans/lab_l1.yaml
  building: Lab
  floor: 1
- id: lab_l2
  map: floorplans/lab_l2.yaml
  building: Lab
  floor: 2
- id: lib_l1
  map: floorplans/lib_l1.yaml
  building: Library
  floor: 1
exits:
- id: lab_l1_stairs_w
  type: stairs
  map: lab_l1
  position:
  - 5.0
  - 19.5
- id: lab_l1_stairs_e
  type: stairs
  map: lab_l1
  position:
  - 55.0
  - 19.5
- id: lab_l1_linkway
  type: linkway
  map: lab_l1
  position:
  - 69.7
  - 19.5
- id: lab_south_door
  type: outdoors
  map: lab_l1
  position:
  - 29.25
  - 1.0
  gps:
  - 42.0560111
  - -87.67864662
- id: lab_north_door
  type: outdoors
  map: lab_l1
  position:
  - 29.25
  - 39.0
  gps:
  - 42.05635332
  - -87.67865027
- id: lab_l2_stairs_w
  type: stairs
  map: lab_l2
  position:
  - 5.0
  - 19.5
- id: lab_l2_stairs_e
  type: stairs
  map: lab_l2
  position:
  - 55.0
  - 19.5
- id: lib_linkway
  type: linkway
  map: lib_l1
  position:
  - 0.3
  - 19.5
- id: lib_south_door
  type: outdoors
  map: lib_l1
  position:
  - 35.25
  - 1.0
  gps:
  - 42.05601652
  - -87.6777282
- id: lib_east_door
  type: outdoors
  map: lib_l1
  position:
  - 59.5
  - 19.5
  gps:
  - 42.05618486
  - -87.67743693
connections:
- - lab_l1_stairs_w
  - lab_l2_stairs_w
- - lab_l1_stairs_e
  - lab_l2_stairs_e
- - lab_l1_linkway
  - lib_linkway
