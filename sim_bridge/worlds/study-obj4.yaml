description: "Table 2: Only the small, green, cube-shaped object (1, ~4%); every action sounds on a sound-maker"
layout: study-24
sound_makers: {colour: green, size: small, shape: cube}
sounding_actions: all
actions:
  # Table 3 has four speeds and four widths; their nominal physical values (the distance
  # nominals stay those of hw/<robot>.yaml).
  speed: {very-slow: 0.5, slow: 1.5, fast: 3.5, very-fast: 6.0}
  width: {very-small: 0.03, small: 0.06, large: 0.10, very-large: 0.14}
