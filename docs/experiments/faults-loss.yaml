# Beyond the paper (issue 17): VMCS and the centralized scheme as messages are lost
# (faults.message_loss: each broadcast a neighbour misses, each station command on each
# hop) in open space, the paper's world; 20 seeds per level.
name: faults-loss
seed: 1702
seeds: 20
base: ../scenarios/default.yaml
scenario:
  uvs: {count: 40}  # at |N| = 10 the centralized scheme times out in 19 of 20 fault-free runs (Fig. 9)
  mission: {completion: delivered}  # the run goes on until the load is home: delivered and lost load count
schemes: [vmcs, centralized]
parameters:
  faults.message_loss: [0, 0.1, 0.3, 0.6, 0.9]
