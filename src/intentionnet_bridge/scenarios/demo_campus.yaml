# Obstacles and pedestrians for maps/demo_campus (positions in metres in each layer's frame; `utm` = UTM 16N).
# kind: box | bin | table | chair | shelf (size [length, width, height] optional); pedestrians walk `path`
# at `speed` m/s, back and forth unless loop: true.
obstacles:
  - {name: crate, kind: box, layer: lab_l1, position: [22.0, 20.6], yaw: 0.2}
  - {name: recycling, kind: bin, layer: lab_l1, position: [38.0, 18.4], colour: [0.1, 0.4, 0.8]}
  - {name: lab_table, kind: table, layer: lab_l1, position: [25.0, 30.0], yaw: 0.0, colour: [0.6, 0.45, 0.3]}
  - {name: lab_chair, kind: chair, layer: lab_l1, position: [25.0, 31.0], yaw: -1.57}
  - {name: books, kind: shelf, layer: lib_l1, position: [14.0, 10.0], yaw: 1.57, colour: [0.45, 0.3, 0.2]}
  - {name: upstairs_box, kind: box, layer: lab_l2, position: [30.0, 20.5], size: [0.8, 0.5, 0.7]}
pedestrians:
  - {name: student, layer: lab_l1, path: [[20.0, 18.6], [50.0, 18.6]], speed: 1.1, colour: [0.7, 0.1, 0.1]}
  - {name: librarian, layer: lib_l1, path: [[15.0, 19.0], [45.0, 19.0], [45.0, 30.0]], speed: 0.8, loop: true,
     colour: [0.2, 0.5, 0.2]}
  - {name: jogger, layer: utm, path: [[443845.0, 4656200.0], [443845.0, 4656150.0]], speed: 2.0,
     colour: [0.9, 0.6, 0.1]}
