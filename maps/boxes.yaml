# The default mission (10 UVs, 5 targets) in the generated boxes world (maps/boxes.bt).
# Every other value is the default; see 'vmcs scenario maps/boxes.yaml'.
world:
  map: boxes.bt          # relative to this file
  unknown: occupied
