description: "Test setting: every object makes sound, but only a fast poke (from any distance) sounds"
layout: playground
sound_makers: all
sounding_actions:
  - {action_type: poke, speed: fast}
