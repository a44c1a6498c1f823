description: "Sect. 6.2, Act.: ~3%, Obj.: 50%: all small objects make sound; only a small-width grasp from close range sounds, poke never"
layout: playground
sound_makers: {size: small}
# The paper says "one particular set of parameters for the grasp" without naming it; we take
# the narrowest grasp from the closest distance, the pair that would hold a small object.
sounding_actions:
  - {action_type: grasp, width: small, distance: close}
