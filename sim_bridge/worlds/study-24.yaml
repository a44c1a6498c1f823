# The simulation study's world (Table 1): 24 objects, every combination of 4 colours,
# 3 sizes and 2 shapes, in two rows of 12 between the two robots. Same frame as
# hw/playground.yaml. Ids are <size>-<colour>-<shape>.
sizes: {small: 0.06, medium: 0.09, large: 0.12}
objects:
  - {id: small-pink-cube, colour: pink, size: small, shape: cube, position: [0.80, 1.10]}
  - {id: small-pink-sphere, colour: pink, size: small, shape: sphere, position: [0.80, 0.90]}
  - {id: medium-pink-cube, colour: pink, size: medium, shape: cube, position: [0.80, 0.70]}
  - {id: medium-pink-sphere, colour: pink, size: medium, shape: sphere, position: [0.80, 0.50]}
  - {id: large-pink-cube, colour: pink, size: large, shape: cube, position: [0.80, 0.30]}
  - {id: large-pink-sphere, colour: pink, size: large, shape: sphere, position: [0.80, 0.10]}
  - {id: small-blue-cube, colour: blue, size: small, shape: cube, position: [0.80, -0.10]}
  - {id: small-blue-sphere, colour: blue, size: small, shape: sphere, position: [0.80, -0.30]}
  - {id: medium-blue-cube, colour: blue, size: medium, shape: cube, position: [0.80, -0.50]}
  - {id: medium-blue-sphere, colour: blue, size: medium, shape: sphere, position: [0.80, -0.70]}
  - {id: large-blue-cube, colour: blue, size: large, shape: cube, position: [0.80, -0.90]}
  - {id: large-blue-sphere, colour: blue, size: large, shape: sphere, position: [0.80, -1.10]}
  - {id: small-green-cube, colour: green, size: small, shape: cube, position: [1.40, 1.10]}
  - {id: small-green-sphere, colour: green, size: small, shape: sphere, position: [1.40, 0.90]}
  - {id: medium-green-cube, colour: green, size: medium, shape: cube, position: [1.40, 0.70]}
  - {id: medium-green-sphere, colour: green, size: medium, shape: sphere, position: [1.40, 0.50]}
  - {id: large-green-cube, colour: green, size: large, shape: cube, position: [1.40, 0.30]}
  - {id: large-green-sphere, colour: green, size: large, shape: sphere, position: [1.40, 0.10]}
  - {id: small-orange-cube, colour: orange, size: small, shape: cube, position: [1.40, -0.10]}
  - {id: small-orange-sphere, colour: orange, size: small, shape: sphere, position: [1.40, -0.30]}
  - {id: medium-orange-cube, colour: orange, size: medium, shape: cube, position: [1.40, -0.50]}
  - {id: medium-orange-sphere, colour: orange, size: medium, shape: sphere, position: [1.40, -0.70]}
  - {id: large-orange-cube, colour: orange, size: large, shape: cube, position: [1.40, -0.90]}
  - {id: large-orange-sphere, colour: orange, size: large, shape: sphere, position: [1.40, -1.10]}
robots:
  jimmy: {home: [0.0, 0.0, 0.0]}
  jenny: {home: [2.2, 0.0, 3.141592653589793]}
