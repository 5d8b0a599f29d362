# The default mission (10 UVs, 5 targets) in the generated forest world (maps/forest.bt).
# Every other value is the default; see 'vmcs scenario maps/forest.yaml'.
world:
  map: forest.bt          # relative to this file
  unknown: occupied
