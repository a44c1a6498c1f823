description: "Table 4: Both actions, when width is very-small, or speed is very-fast (6, 25%); every object is a sound-maker"
layout: study-24
sound_makers: all
sounding_actions:
  - {action_type: grasp, width: very-small}
  - {action_type: poke, speed: very-fast}
actions:
  # Table 3 has four speeds and four widths; their nominal physical values (the distance
  # nominals stay those of hw/<robot>.yaml).
  speed: {very-slow: 0.5, slow: 1.5, fast: 3.5, very-fast: 6.0}
  width: {very-small: 0.03, small: 0.06, large: 0.10, very-large: 0.14}
