seed: 010
uvs:
  count: 0x10
