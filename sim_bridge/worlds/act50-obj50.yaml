description: "Sect. 6.2, Act.: 50%, Obj.: 50%: all small objects make sound; poke always produces a sound"
layout: playground
sound_makers: {size: small}
sounding_actions:
  - {action_type: poke}
