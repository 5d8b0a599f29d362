mission:
  schedule: continuous
  interval_s: 0.5
  gateway_m: [10, 20, 5]
vmcs:
  mappings: [tx_power]
  collision_range_per_comm_range: 0.5
network:
  delay: {model: fixed, one_hop_s: 0.02}
