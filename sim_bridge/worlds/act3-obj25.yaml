description: "Sect. 6.2, Act.: ~3%, Obj.: 25%: only the small green object makes sound; only a small-width grasp from close range sounds, poke never"
layout: playground
sound_makers: {id: small-green}
sounding_actions:
  - {action_type: grasp, width: small, distance: close}
