# Golden case: VMCS with the geodesic and yield escape methods in the urban world.
world: {map: ../../../maps/urban.bt}
scheme: vmcs-geodesic-yield
uvs: {count: 10}
mission: {targets: 5}
time: {timeout_s: 20}
seed: 8
