# The playground of the physical experiment (Sect. 6 of Cakmak et al.): four spheres of two
# colours and two sizes at fixed, known places, and the two robots' home poses.
#
# Frame: x forward from Jimmy's home, y to his left, metres; yaw in radians, counter-clockwise
# from +x. The robots face each other across the row of objects, so each sees all four from
# home. The behaviour node reads this file for the objects' known places; the simulated world
# reads it too, plus a setting file (sim_bridge/worlds/) that says which objects make a sound.
# Nothing here says which objects are sound-makers: the robots must find that out.
objects:
  - {id: small-green, colour: green, size: small, position: [0.80, 0.36]}
  - {id: large-pink,  colour: pink,  size: large, position: [0.80, 0.12]}
  - {id: small-pink,  colour: pink,  size: small, position: [0.80, -0.12]}
  - {id: large-green, colour: green, size: large, position: [0.80, -0.36]}
# Sphere diameters per size class (docs/architecture.md: small 0.06 m, large 0.12 m).
sizes:
  small: 0.06
  large: 0.12
robots:
  jimmy: {home: [0.0, 0.0, 0.0]}
  jenny: {home: [1.60, 0.0, 3.141592653589793]}
