# reflo-map 1
frame: map
reflector_radius: 0.04        # metres, default for every reflector
reflectors:
  - {id: 1, x: 1.338, y: -1.666, init: true}
  - {id: 2, x: 8.51, y: -1.728, init: true}
  - {id: 10, x: 1.391, y: 1.785, init: true}
  - {id: 11, x: 6.162, y: 1.744, init: true}
