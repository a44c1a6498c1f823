# A talker and a listener per robot, the listener remapped onto the talker's topic.
name: talker_listener
arguments:
  robots: {default: "jimmy", description: robots to start a pair for}
  topic: talk
nodes:
  - for_each: {robot: "${robots}"}
    namespace: ${robot}
    nodes:
      - executable: talker
        package: pmtest_nodes
        remappings: {chatter: "${topic}"}
      - executable: listener
        package: pmtest_nodes
        name: ear
        remappings: {chatter: "${topic}"}
