# The workspace demo of rki (until the full mobile demo exists): the topology
# node publishes the lecture building's topological map and serves routes;
# the route client, a separate process, receives the map and asks for the
# lecture's route Room23 -> Room12, prints it and exits, which ends the set.
nodes:
  - name: topology
    package: rki_mobile
    executable: topology_node
    parameters:
      default_method: shortest
  - name: route_client
    package: rki_mobile
    executable: route_client_node
    parameters:
      start: Room23
      goal: Room12
      method: shortest
      timeout_s: 20.0
