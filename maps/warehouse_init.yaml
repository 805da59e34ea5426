# reflo-map 1
frame: map
reflector_radius: 0.04        # metres, default for every reflector
reflectors:
  - {id: 1, x: 6.407426329424771, y: 2.855, init: true}
  - {id: 2, x: 10.54448471876335, y: 2.855, init: true}
  - {id: 11, x: 6.568345075998394, y: 4.145, init: true}
  - {id: 12, x: 10.438631594917691, y: 4.145, init: true}
  - {id: 22, x: 6.469836912231677, y: 7.555, init: true}
  - {id: 23, x: 10.404670776490404, y: 7.555, init: true}
  - {id: 33, x: 6.5520739946657764, y: 8.844999999999999, init: true}
  - {id: 34, x: 10.57095679164535, y: 8.844999999999999, init: true}
  - {id: 44, x: 10.367312882664853, y: 12.255, init: true}
  - {id: 55, x: 6.632650100914887, y: 13.545, init: true}
  - {id: 175, x: 2.92378752262412, y: 0.045, init: true}
  - {id: 177, x: 9.132130317641025, y: 0.045, init: true}
  - {id: 195, x: 0.045, y: 3.8378459882069564, init: true}
  - {id: 197, x: 0.045, y: 9.893521473443377, init: true}
