# Beyond the paper (issue 17): VMCS and the centralized scheme as UVs fail (exponential
# lifetimes, faults.uv_failure_rate_per_s) in open space, the paper's world, where both
# complete without faults; 20 seeds per level. At 0.02/s a UV fails with probability
# 1 - exp(-0.02 x 60) = 70 % within the timeout. (centralized-ompl flies the centralized
# scheme's straight lines where there is nothing to plan around; docs/results.md says why
# the cluttered worlds are not used here.)
name: faults-failures
seed: 1701
seeds: 20
base: ../scenarios/default.yaml
scenario:
  uvs: {count: 40}  # at |N| = 10 the centralized scheme times out in 19 of 20 fault-free runs (Fig. 9)
  mission: {completion: delivered}  # the run goes on until the load is home: delivered and lost load count
schemes: [vmcs, centralized]
parameters:
  faults.uv_failure_rate_per_s: [0, 0.005, 0.01, 0.02, 0.05]
