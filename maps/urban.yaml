# The default mission (10 UVs, 5 targets) in the generated urban world (maps/urban.bt).
# Every other value is the default; see 'vmcs scenario maps/urban.yaml'.
world:
  map: urban.bt          # relative to this file
  unknown: occupied
