description: "Sect. 6.2, Act.: 50%, Obj.: 25%: only the small green object makes sound; poke always produces a sound"
layout: playground
sound_makers: {id: small-green}
sounding_actions:
  - {action_type: poke}
