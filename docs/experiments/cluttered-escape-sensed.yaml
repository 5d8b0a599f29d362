# Beyond the paper (issue 13): the geodesic escape on what the UVs have sensed. With
# world.sensing_map every UV builds its own OctoMap from its ray scans, and vmcs-geodesic makes
# its fields on that map (cells it has not seen count as free), not on the scenario's world.
# Plain vmcs runs beside them with the same sensing, for the cost of mapping alone.
name: cluttered-escape-sensed
seed: 319
seeds: 30
base: ../scenarios/default.yaml
scenario:
  mission: {completion: targets_empty}
  world: {sensing_map: true}
schemes: [vmcs, vmcs-geodesic, vmcs-geodesic-yield]
parameters:
  world.map: [../../maps/forest.bt, ../../maps/urban.bt, ../../maps/boxes.bt]
