# Golden case: links through the forest's trunks by COST 231's multi-wall model.
world: {map: ../../../maps/forest.bt}
uvs: {count: 12}
mission: {targets: 4}
time: {timeout_s: 15}
network: {link_model: multi_wall, wall_loss_db: 3.4}
seed: 5
